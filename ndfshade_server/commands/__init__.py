"""The server's subcommands of the `ndfshade` CLI (`serve`, `worker`, `db`), added to it through the
``ndfshade.commands`` entry-point group (pyproject.toml), so the core's CLI never imports the server.
Each imports the server only when run, so `ndfshade --help` stays quick."""
