"""Paint by example: the NDF that explains an image of a known scene, or a measured isotropic BRDF.

`image` solves the reference tier's model for the NDF texels given a target image (`target` reads
it; `system` builds the linear map from texels to pixels; `solve` the bounded least squares with its
smoothness prior); `measured` fits the model to a MERL BRDF (`merl` reads the file). docs/model.md,
"Paint by example", states the relations and their assumptions.
"""
