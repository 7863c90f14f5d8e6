# Layer 'pipeline': sources are added by its implementation.
