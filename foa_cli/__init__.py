"""foa: verbal focus-of-attention task models from recorded demonstrations."""

__version__ = "0.1.0"
