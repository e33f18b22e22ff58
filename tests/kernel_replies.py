"""One workaround for executing the notebooks, shared by tests/test_notebooks.py and the docs build (docs/conf.py)."""

from __future__ import annotations


def poll_kernel_replies_in_short_steps() -> None:
    """Work around jupyter/nbclient#312: after a cell that displays ipywidgets (the notebooks' sliders) the
    kernel's execute_reply is sometimes not seen until the cell's whole timeout has passed (measured here:
    2 of 3 runs of notebook 1 waited the full timeout, then went on without an error).  Waiting in steps of
    0.5 s sees it at once (0 of 4 runs waited)."""
    import time
    from queue import Empty

    from jupyter_client.channels import AsyncZMQSocketChannel

    wait = AsyncZMQSocketChannel.get_msg
    if getattr(wait, "_short_steps", False):
        return

    async def get_msg(self, timeout=None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            step = 0.5 if deadline is None else min(0.5, max(0.0, deadline - time.monotonic()))
            try:
                return await wait(self, timeout=step)
            except Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise

    get_msg._short_steps = True
    AsyncZMQSocketChannel.get_msg = get_msg
