"""Running the pipeline: jobs and their cache, the executors (local pool, Ray), the stage runner,
progress, provenance, paths, and loading model files from others safely."""
