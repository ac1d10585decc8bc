"""The final policy: weighted GAIL (``imitation``) and its evaluation with the true reward, the
one place it is read (``evaluation``)."""
