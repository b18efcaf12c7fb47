"""Work off the request path: the embedded worker pools, the PostgreSQL job queue and its workers, the jobs,
single flights."""
