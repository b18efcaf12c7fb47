"""The HTTP routes, one `APIRouter` module per resource; `app.create_app` includes them in the order the
OpenAPI document lists them (service, materials, material renders, meshes, environments, library, render,
infer, jobs, pages)."""
