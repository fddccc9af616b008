"""Geometry: parametric object meshes."""
