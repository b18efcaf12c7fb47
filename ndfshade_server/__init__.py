"""The ndfshade web server (installed as `ndfshade_server`)."""
