"""`python -m ndfshade_server ...` is `ndfshade serve ...`."""

import sys

from .serve import main

sys.exit(main())
