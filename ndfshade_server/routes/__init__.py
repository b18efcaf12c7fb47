"""The HTTP routes, one `APIRouter` module per resource; `ndfshade_server.app` includes them in this order."""
