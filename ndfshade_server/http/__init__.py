"""HTTP plumbing below the routes: connections, middleware, bounded bodies, request parsing, errors, caching headers."""
