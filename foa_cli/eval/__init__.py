"""Evaluation: the paper's comparison (verbal FoA, no FoA, BSN) over datasets with truth, and the parser's benchmark."""
