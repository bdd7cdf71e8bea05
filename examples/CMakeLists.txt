# Example case files are used in place by tests and the README's main job.
