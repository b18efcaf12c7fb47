"""Meshes: the `MeshData` every renderer draws (`data`), builtin meshes (`builtin`), tangent
frames (`frame`), and safe ingest of uploaded files (`ingest` with its `limits`, `headers`,
`gltf`, `clean`, `packing` and `cache` steps)."""
