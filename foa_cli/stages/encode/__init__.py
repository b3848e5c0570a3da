"""encode (paper III-C): the task templates filled from the verbal FoA."""
