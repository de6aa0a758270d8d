"""Robot dynamic identification with pluggable differentiators."""
