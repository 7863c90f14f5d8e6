# Layer 'flight': sources are added by its implementation.
