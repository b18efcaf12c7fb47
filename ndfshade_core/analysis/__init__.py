"""Analysis of a painted BRDF: directional albedo and energy (README.md, "Energy")."""
