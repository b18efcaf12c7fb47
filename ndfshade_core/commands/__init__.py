"""Subcommands of the `ndfshade` CLI, one module each."""
