"""The optimisation loop the detector's two stages share: use ``run_steps`` with a function that gives
one batch's loss."""

from __future__ import annotations

from collections.abc import Callable

import torch


def run_steps(optimiser: torch.optim.Optimizer, schedule: torch.optim.lr_scheduler.LRScheduler, steps: int,
              loss_of_step: Callable[[], torch.Tensor], on_progress: Callable[[int, float], None] | None,
              report_every: int) -> list[float]:
    """``steps`` optimiser and schedule steps on the losses ``loss_of_step`` gives; the mean loss of each
    ``report_every`` steps (and of the last few), each also passed to ``on_progress`` with its step."""
    history, total = [], 0.0
    for step in range(steps):
        value = loss_of_step()
        optimiser.zero_grad()
        value.backward()
        optimiser.step()
        schedule.step()
        total += value.item()
        if (step + 1) % report_every == 0 or step + 1 == steps:
            history.append(total / ((step % report_every) + 1))
            total = 0.0
            if on_progress:
                on_progress(step + 1, history[-1])
    return history
