"""`ndfshade bench`: fixed scenes (`scenes`), the tier run and its report (`run`), the GL
baselines it is measured against (`baselines`) and the CPU rows (`cpu`)."""
