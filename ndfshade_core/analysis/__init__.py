"""Analysis of a painted BRDF: directional albedo and energy (docs/model.md, "Energy")."""
