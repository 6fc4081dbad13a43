"""The executive: YAML tree format, node registry, builder, runner and CLI."""
