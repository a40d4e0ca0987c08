"""The app's engines: in this process (a thread, :mod:`rlplay.core.run.jobs`) or in a worker
process (:mod:`rlplay.core.run.remote`); both take the same jobs and named commands."""

from rlplay.core.run.jobs import RELOAD, Engine, Job, fair  # noqa: F401
from rlplay.core.run.remote import ProcessEngine  # noqa: F401
