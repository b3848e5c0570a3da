"""Simulated demonstrations (``foa synth``): a rendered scene, a skeleton, a transcript."""
