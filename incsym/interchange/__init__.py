"""Interchange with the peer GR(1) tools: read gr1c and slugs files, write them."""
