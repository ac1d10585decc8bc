"""The state-only GAIL discriminator D(s, s') (paper Eqs. 5-8).

Labels follow the paper: 0 for demonstration transitions, 1 for the policy's. So D(s, s') is the
probability that a transition comes from the imitator, which is exactly the transferability
score w(s, s') = D_k(s, s') of Eq. 6; the policy's reward is high where a transition looks like a
demonstration (D small).

With ``absorbing`` (after DAC, Kostrikov et al., ICLR 2019) each side of a transition carries one
more input, 1 for the absorbing state that follows an episode's termination. Unlike DAC's single
absorbing state, ours keeps the state the episode ended in (see ``with_absorbing_ends``), so
the discriminator learns what ending *there* is worth: a push that ends at the goal, where the
demonstrations end, against one that knocks the box off, where they never do.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from oodil.data.limits import mlp_parameters
from oodil.runtime.model_files import ModelFileError, check_network, load_tensors, model_field


class TransitionDiscriminator(nn.Module):
    """MLP on (s, s') normalised by the demonstrations' state statistics; outputs a logit."""

    def __init__(self, obs_dim: int, hidden: tuple[int, ...], mean: np.ndarray,
                 std: np.ndarray, absorbing: bool = False) -> None:
        super().__init__()
        self.absorbing = absorbing
        layers: list[nn.Module] = []
        width = 2 * (obs_dim + absorbing)
        for h in hidden:
            layers += [nn.Linear(width, h), nn.Tanh()]
            width = h
        layers.append(nn.Linear(width, 1))
        self.net = nn.Sequential(*layers)
        self.register_buffer("mean", torch.as_tensor(np.concatenate([mean, mean]),
                                                     dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(np.concatenate([std, std]),
                                                    dtype=torch.float32))

    def logits(self, s: torch.Tensor, s_next: torch.Tensor,
               absorbed: torch.Tensor | None = None,
               next_absorbed: torch.Tensor | None = None) -> torch.Tensor:
        """``absorbed``/``next_absorbed`` (0/1 floats, only with ``absorbing``): that side is
        the absorbing state entered from the state it holds; None means no side is."""
        return self.net(self.features(s, s_next, absorbed, next_absorbed)).squeeze(-1)

    def features(self, s: torch.Tensor, s_next: torch.Tensor,
                 absorbed: torch.Tensor | None = None,
                 next_absorbed: torch.Tensor | None = None) -> torch.Tensor:
        """The network's input: (s, s') standardised, with the absorbing flags if any."""
        x = (torch.cat([s, s_next], dim=-1) - self.mean) / self.std
        if self.absorbing:
            zero = torch.zeros(x.shape[:-1], dtype=x.dtype)
            a = zero if absorbed is None else absorbed
            b = zero if next_absorbed is None else next_absorbed
            d = s.shape[-1]
            x = torch.cat([x[..., :d], a[..., None], x[..., d:], b[..., None]], dim=-1)
        elif absorbed is not None or next_absorbed is not None:
            raise ValueError("absorbing-state flags need a discriminator built with absorbing")
        return x

    @torch.no_grad()
    def logit_policy(self, s: np.ndarray, s_next: np.ndarray, batch: int = 65536
                     ) -> np.ndarray:
        """logit D(s, s'): log-odds that the imitator produced the transition."""
        out = [self.logits(torch.as_tensor(s[i:i + batch], dtype=torch.float32),
                           torch.as_tensor(s_next[i:i + batch], dtype=torch.float32)).numpy()
               for i in range(0, len(s), batch)]
        return np.concatenate(out) if out else np.zeros(0, dtype=np.float32)

    def probability_policy(self, s: np.ndarray, s_next: np.ndarray,
                           batch: int = 65536) -> np.ndarray:
        """D(s, s') in [0, 1]: how likely the imitator produced the transition."""
        logit = torch.from_numpy(self.logit_policy(s, s_next, batch))
        return torch.sigmoid(logit).numpy()

    @torch.no_grad()
    def reward(self, s: np.ndarray, s_next: np.ndarray, form: str = "positive",
               absorbed: np.ndarray | None = None,
               next_absorbed: np.ndarray | None = None) -> np.ndarray:
        """The policy's reward per transition: ``positive`` -log D (>= 0, GAIL's original form,
        which never makes ending an episode early attractive) or ``logit`` log(1 - D) - log D."""
        def flags(f: np.ndarray | None) -> torch.Tensor | None:
            return None if f is None else torch.as_tensor(f, dtype=torch.float32)

        logit = self.logits(torch.as_tensor(s, dtype=torch.float32),
                            torch.as_tensor(s_next, dtype=torch.float32),
                            flags(absorbed), flags(next_absorbed))
        if form == "logit":
            return (-logit).numpy()
        return F.softplus(-logit).numpy()


def discriminator_loss(disc: TransitionDiscriminator, demo: tuple[torch.Tensor, ...],
                       policy: tuple[torch.Tensor, ...]) -> torch.Tensor:
    """Binary cross-entropy with the paper's labels: demonstrations 0, policy 1 (Eq. 5).
    Each side is (s, s') or, with absorbing states, (s, s', absorbed, next_absorbed)."""
    d_logit = disc.logits(*demo)
    p_logit = disc.logits(*policy)
    return (F.binary_cross_entropy_with_logits(d_logit, torch.zeros_like(d_logit))
            + F.binary_cross_entropy_with_logits(p_logit, torch.ones_like(p_logit)))


def gradient_penalty(disc: TransitionDiscriminator, demo: tuple[torch.Tensor, ...],
                     policy: tuple[torch.Tensor, ...], alpha: torch.Tensor) -> torch.Tensor:
    """(||grad D|| - 1)^2 at points between demonstration and policy inputs (Gulrajani et al.
    2017, as DAC uses it): it keeps the discriminator from becoming so sharp that the policy's
    reward stops pointing anywhere. Taken on the standardised input, so that no state dimension
    dominates by its units. ``alpha``: (batch, 1) mixing weights in [0, 1]."""
    mixed = (alpha * disc.features(*demo) + (1 - alpha) * disc.features(*policy)).detach()
    mixed.requires_grad_(True)
    grad, = torch.autograd.grad(disc.net(mixed).sum(), mixed, create_graph=True)
    return ((grad.norm(dim=-1) - 1) ** 2).mean()


def save_discriminator(path: str, disc: TransitionDiscriminator) -> None:
    """Weights and the shape needed to rebuild it (``load_discriminator``)."""
    hidden = tuple(m.out_features for m in disc.net if isinstance(m, nn.Linear))[:-1]
    torch.save({"obs_dim": disc.mean.shape[0] // 2, "hidden": hidden,
                "absorbing": disc.absorbing, "state": disc.state_dict()}, path)


def load_discriminator(path: str) -> TransitionDiscriminator:
    """A discriminator ``save_discriminator`` wrote; its shape is checked against the size
    limits before the network is built."""
    blob = load_tensors(path)
    d = model_field(blob, "obs_dim", int, path)
    hidden = tuple(model_field(blob, "hidden", tuple | list, path))
    absorbing = bool(blob.get("absorbing", False))
    check_network(d, hidden, path,
                  lambda dim, w: mlp_parameters([2 * (dim + absorbing), *w, 1]))
    try:
        disc = TransitionDiscriminator(d, hidden, np.zeros(d), np.ones(d),
                                       absorbing=absorbing)
        disc.load_state_dict(model_field(blob, "state", dict, path))
    except (RuntimeError, TypeError, ValueError) as exc:
        raise ModelFileError(f"{path}: its weights do not fit the network it names "
                             f"({str(exc).splitlines()[0]})") from exc
    disc.eval()
    return disc
