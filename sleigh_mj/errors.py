"""The package's error types: bad arguments in the library's own words, and runtime failures.

No equation of the paper is implemented here.  A library function that is given a bad
value raises :class:`ArgumentError` (a ``ValueError``) naming its *Python* argument
(``spread``, ``periods``, ``nu1``) and the allowed range; it never names a command-line
flag.  A failure during a run raises a type of its own, never a ``ValueError``:

=========================  ==================================================================
type                       raised when
=========================  ==================================================================
:class:`ArgumentError`     an argument is out of its range, or a run asked for is beyond the
                           limits of :mod:`sleigh_mj.runtime.limits` (a ``ValueError``)
:class:`SimulationError`   a run fails: an orbit of the reduced model escapes
                           (:class:`DivergenceError`); the MuJoCo layer's own
                           ``fullbody.MuJoCoWarning`` (instability) and its
                           ``ConstraintLost`` are RuntimeErrors defined there
:class:`ModelError`        a model set up in Python cannot be run as configured (for example
                           the damper's exact drive with an explicit integrator): a
                           programming error of the caller, not bad input
:class:`RenderError`       no usable OpenGL backend, or the video encoder failed
:class:`WriteError`        an output could not be written at the end of a run (an ``OSError``)
:class:`WorkersLost`       a Dask scheduler or its workers went away in the middle of a run
                           (its chunks cancelled under it; the finished ones are kept)
=========================  ==================================================================

The command line (:mod:`sleigh_mj.cli`) alone maps Python arguments to flags and these
types to exit statuses (2 bad input, 1 runtime failure); see its module docstring.

The text of an :class:`ArgumentError` is a template in which the argument names are
written ``{arg}`` (all of them, joined by ``/``) or ``{arg0}``, ``{arg1}``, ... (one each);
``str(error)`` fills in the Python names and :meth:`ArgumentError.text` any other names
(the command line's flags).
"""

from __future__ import annotations

__all__ = [
    "ArgumentError",
    "SimulationError",
    "DivergenceError",
    "ModelError",
    "RenderError",
    "WriteError",
    "WorkersLost",
]


class ArgumentError(ValueError):
    """A bad argument value, in the library's words: the Python argument and its range.

    Parameters
    ----------
    arg : str or tuple of str
        The Python argument (``"spread"``), or the arguments that set a quantity together
        (``("transient", "periods")``, written ``transient/periods``).  A parameter of
        :class:`~sleigh_mj.params.SleighParams` is named by its field (``"nu1"``).
    template : str
        The message; ``{arg}`` stands for the names joined by ``/`` and ``{arg0}``,
        ``{arg1}``, ... for each one; it names them at least once, as a rule first (the
        message leads with what is wrong).  Only these exact tokens are replaced (no other
        brace is read), so values quoted in the text may contain anything.

    Attributes
    ----------
    arg : str
        The first (or only) argument named.
    names : tuple of str
        Every argument named, in order.
    template : str

    Examples
    --------
    >>> e = ArgumentError("spread", "{arg} must be > 0, got -1")
    >>> str(e), e.arg
    ('spread must be > 0, got -1', 'spread')
    >>> e.text({"spread": "--start-spread"}.get)
    '--start-spread must be > 0, got -1'
    """

    def __init__(self, arg, template: str):
        names = (arg,) if isinstance(arg, str) else tuple(arg)
        if not names or not all(isinstance(n, str) and n for n in names):
            raise TypeError(f"ArgumentError needs one or more argument names, got {arg!r}")
        if "{arg" not in template:
            raise TypeError(
                f"an ArgumentError's text names its argument ({{arg}}), got {template!r}"
            )
        self.arg = names[0]
        self.names = names
        self.template = template
        super().__init__(self.text())

    def text(self, name_of=None) -> str:
        """The message with each argument written as ``name_of(name)``.

        Parameters
        ----------
        name_of : callable, optional
            ``name -> str or None``; None (or no callable) keeps the Python name.
        """
        shown = [(name_of(n) if name_of else None) or n for n in self.names]
        out = self.template.replace("{arg}", "/".join(shown))
        for i, s in enumerate(shown):
            out = out.replace(f"{{arg{i}}}", s)
        return out

    def __reduce__(self):  # pickles across worker processes with its names
        return (type(self), (self.names, self.template))


class SimulationError(RuntimeError):
    """A run failed: the state left every bounded region, or the integrator broke down."""


class DivergenceError(SimulationError):
    """A trajectory left every bounded region (``|p|`` or ``|z|`` > ``P_ESCAPE``) or became NaN."""


class ModelError(RuntimeError):
    """A model configured in Python that the code cannot run as set up (a programming error
    of the caller, such as an integrator the model's drive is not solved for); the command
    line never builds one, and would report it as a runtime failure (exit status 1)."""


class RenderError(RuntimeError):
    """No usable OpenGL backend, or the encoder failed."""


class WriteError(OSError):
    """An output file could not be written at the end of a run (disk full, folder gone);
    no partial file is left.  An ``OSError``: ``errno``, ``strerror`` and ``filename`` as
    for the error that caused it."""


class WorkersLost(RuntimeError):
    """The executor lost its Dask scheduler or workers in the middle of a run: the chunks
    still running were cancelled under it (a ``concurrent.futures.CancelledError`` that this
    package did not ask for).  The chunks finished before are kept where the run keeps
    parts."""
