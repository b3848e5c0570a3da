"""parse (paper III-B-1): the instruction's task candidates, target name and attributes."""
