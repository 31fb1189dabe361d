"""The runner's non-finite watch: whether a NaN or an infinite value has
reached a roledrake system, and which (``docs/guide/reliability.md``, "Non-finite signals").
"""

from __future__ import annotations

import math
from typing import List, Optional

import numpy as np
from pydrake.systems.framework import PortDataType

from roledrake.diagram import CooperationDiagram


class NonFiniteWatch:
    """Finds a non-finite value reaching a roledrake system, cheaply.

    :meth:`is_finite` (the runner calls it once per learning period) copies
    every discrete state group (through views taken once) into one buffer
    and dots it with zeros, which gives NaN exactly when a value is NaN or
    infinite: every input that a system stores or integrates lands there
    within the tick. It also reads the inputs that no state holds: the
    panel state as the metrics see it and, when the diagram has them, the
    features' signals as the encoder reads them (which cover the features'
    panel state and acceleration). Only when a check fails does
    :meth:`describe` look for the culprit.

    Args:
        system: the built diagram and its parts.
        root_context: the context the simulator advances.
        skip: (system, state group index) pairs not to watch per tick.
    """

    def __init__(self, system: CooperationDiagram, root_context,
                 skip=()):
        self._diagram = system.diagram
        self._root = root_context
        self.watched = [part for part in (
            system.human, system.admittance, system.features, system.encoder,
            system.allocator, system.metrics) if part is not None]
        views = []
        for subsystem in self._diagram.GetSystems():
            context = subsystem.GetMyContextFromRoot(root_context)
            for group in range(context.num_discrete_state_groups()):
                if (subsystem, group) not in skip:
                    views.append(context.get_discrete_state(group)
                                 .get_value())
        self._views = views
        self._buffer = np.empty(sum(view.size for view in views))
        self._zeros = np.zeros(self._buffer.size)
        self._panel = system.metrics.GetInputPort("panel_state")
        self._metrics_context = system.metrics.GetMyContextFromRoot(
            root_context)
        # The features' signals as their reader sees them.
        self._signals = None
        reader = system.encoder or system.features
        if reader is not None:
            self._signals = (reader.GetInputPort("signals") if reader is
                             system.encoder else
                             reader.GetOutputPort("signals"))
            self._signals_context = reader.GetMyContextFromRoot(root_context)

    def is_finite(self) -> bool:
        """True if nothing watched is NaN or infinite."""
        np.concatenate(self._views, out=self._buffer)
        if math.isnan(self._buffer @ self._zeros):
            return False
        return bool(np.isfinite(self._panel.Eval(self._metrics_context)).all()
                    and (self._signals is None or np.isfinite(
                        self._signals.Eval(self._signals_context)).all()))

    def describe(self) -> Optional[str]:
        """"non-finite: ..." naming the culprits, or None if none is found.

        A roledrake system whose state is not finite is named with its
        non-finite input ports ("admittance.f_h"), or "<system> state" when
        its inputs are finite; any other system by its state. Without a bad
        state of a roledrake system, the roledrake systems' non-finite
        input ports are named (after a station's bad state, if any: an
        infinite hand force makes the plant's state non-finite within the
        tick, before the watch).
        """
        names, watched_state_bad = [], False
        for subsystem in self._diagram.GetSystems():
            context = subsystem.GetMyContextFromRoot(self._root)
            finite = all(np.isfinite(context.get_discrete_state(group)
                                     .get_value()).all() for group in
                         range(context.num_discrete_state_groups()))
            if not finite:
                watched = subsystem in self.watched
                watched_state_bad = watched_state_bad or watched
                ports = self._bad_inputs(subsystem) if watched else []
                names += ports or [f"{subsystem.get_name()} state"]
        if not watched_state_bad:
            for subsystem in self.watched:
                names += self._bad_inputs(subsystem)
        unique = list(dict.fromkeys(names))
        return "non-finite: " + ", ".join(unique) if unique else None

    def _bad_inputs(self, subsystem) -> List[str]:
        context = subsystem.GetMyContextFromRoot(self._root)
        names = []
        for index in range(subsystem.num_input_ports()):
            port = subsystem.get_input_port(index)
            if port.get_data_type() != PortDataType.kVectorValued:
                continue
            try:
                value = port.Eval(context)
            except Exception:  # unconnected, or its source raises on NaN
                continue
            if not np.isfinite(value).all():
                names.append(f"{subsystem.get_name()}.{port.get_name()}")
        return names
