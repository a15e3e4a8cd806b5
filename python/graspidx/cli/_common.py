"""What more than one sub-command needs: a connection to a Dask scheduler."""

from __future__ import annotations

from typing import Any

from ..distributed import _require_dask
from ..exceptions import DistributedError


def _connect(address: str, timeout: float = 20.0) -> Any:  # a dask.distributed.Client
    """A Dask client connected to the scheduler at ``address`` (``tcp://host:8786``)."""
    dd = _require_dask()
    try:
        return dd.Client(address, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise DistributedError(
            f"cannot connect to the Dask scheduler at {address!r}: {exc}"
        ) from exc
