"""Materials that leave ndfshade: glTF 2.0 binary export (`glb`) with a standard PBR
approximation (`pbr`), and the import that restores the painted material from it."""
