# Layer 'sim': sources are added by its implementation.
