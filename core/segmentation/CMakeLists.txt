# Layer 'segmentation': sources are added by its implementation.
