"""Derived bytes (thumbnails, packed meshes, radiance): the bounded disk cache of each node, and the table all share."""
