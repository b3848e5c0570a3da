"""The method's four stages (paper III), each in its room: parse -> select -> detect -> encode.

Each room holds the stage's computation and a ``stage`` module that reads its
inputs and writes its artifacts through the runner (foa_cli.pipeline).
"""
