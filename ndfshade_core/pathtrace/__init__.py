"""The `pathtraced` tier: the painted material as a Mitsuba 3 BSDF (`bsdf`, `lobes`), our scene as a
Mitsuba scene (`scene`) and the path-traced render (`render`); the variant it runs in (`variant`)."""
