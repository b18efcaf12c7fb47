"""The pathtraced tier's defaults and bounds, apart so the command line reads them without loading Mitsuba."""

DEFAULT_SPP = 64
DEFAULT_MAX_DEPTH = 8
MAX_SPP = 1 << 16
MAX_DEPTH = 64
