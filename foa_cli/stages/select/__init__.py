"""select (paper III-B-2): every object detected and measured, then the target's locations by the FoA."""
