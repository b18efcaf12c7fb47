"""Server tests: a real uvicorn process, SQLite store and render worker processes."""
