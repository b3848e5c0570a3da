"""select (paper III-B-2): every object detected and measured, then the target's locations by the FoA."""

# The colour names a detection can have: six hue bins of 60 degrees (red at 0), black and white (HSV value and
# saturation, select.color_*). The parser takes its colour words from here, so a colour said can match.
COLOR_LABELS = ("red", "yellow", "green", "cyan", "blue", "magenta", "black", "white")
