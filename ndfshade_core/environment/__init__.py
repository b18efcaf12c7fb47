"""Environment lighting: the equirectangular mapping, the scene field, image decoding, builtins."""
