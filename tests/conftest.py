from hypothesis import settings  # noqa: E402

# Property tests draw the same examples on every run (same inputs, same results).
settings.register_profile("reproducible", derandomize=True, deadline=None)
settings.load_profile("reproducible")
