"""Symbolic derivation and code generation for rigid-body motion."""
