"""Multibody mechanics: the walker equations by Kane's method and code generation."""
