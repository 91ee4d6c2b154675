"""Hypothesis profiles. Locally (``default``) each run draws fresh examples and keeps any failing one in
.hypothesis/ to retry first; ``.ci/run`` loads ``ci`` (HYPOTHESIS_PROFILE=ci), derandomized, so that CI's
verdict depends on the commit alone and a failure it prints can be rerun here as it was."""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
