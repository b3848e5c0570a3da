"""detect (paper III-B-3): the grasp-release FoA, timed at contact."""
