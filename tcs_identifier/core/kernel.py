# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Compile a model's expressions into numba functions, joined with the sample loop and a law.

Only what depends on the model is generated, from the checked expression tree (never
from the file's text: only whitelisted node types become code):

- ``pieces(sa, sb, h, pn, pa, pb, za, zb)``: over one piece of a sample interval, the
  filters (35) stepped exactly for a linear input (:mod:`.filters`) and the regressors
  phi_o and outputs z_o of every equation (13)-(17) at both ends;
- ``initialize(v0, p, z, phi)``: filters, outputs and regressors at the first sample;
- ``switch_values(s, x)``: the arguments of ``abs``/``sign`` at a sample (eq (38));
- ``physical(th, out)``: the physical parameters of the model file's ``parameters``;
- the sizes and state offsets the loop reads, as constants.

Every emitted line says in a comment which equation and which regressor or output it
comes from.  The hand-written sample loop (:func:`.sampleloop.advance`) is copied in
below them and the law's step function imported, so one module per (model, law) holds
the whole per-sample work; the gains are data (the law's parameter array), so changing
them compiles nothing.  The same kernel serves one sample (the ROS node) and a million
(a bag): both give the same numbers, and fast.

Generated sources are written to a cache folder (``$TCS_KERNEL_CACHE``, default
``~/.cache/tcs_identifier/kernels``; a subfolder per :func:`environment_tag`) under a
name made from the hash of their text (no path in it: the key does not depend on where
the checkout is) and imported from there, so numba's on-disk cache spares later
processes the compilation.
"""

import hashlib
from importlib import metadata
import importlib.util
import inspect
import os
from pathlib import Path
import sys
import tempfile
from types import ModuleType
from typing import Callable, Dict, List, Optional, Tuple

import numba
import numpy as np

from . import expressions as ex
from . import sampleloop
from .models import Equation, Model

_LOADED: Dict[str, ModuleType] = {}
_MODES = {'linear': sampleloop.LINEAR, 'hold': sampleloop.HOLD, 'auto': sampleloop.AUTO}


def _comment(text: str) -> str:
    """Return ``text`` fit for a one-line comment (whitespace folded, printable only)."""
    return ''.join(ch for ch in ' '.join(str(text).split()) if ch.isprintable())


class _Gen:
    """Emit straight-line code for the nodes of a model, each node once."""

    def __init__(self, model: Model, mode: str) -> None:
        self.model = model
        self.mode = mode             # 'segment' (values at both piece ends) or 'point'
        self.lines: List[str] = []
        self.names: Dict[str, Tuple[str, str]] = {}
        self.sig = {s: i for i, s in enumerate(model.signals)}
        self.params = {p: i for i, p in enumerate(model.params)}
        self.count = 0
        self.context = ''

    def emit(self, text: str, node: Optional[ex.Node] = None) -> None:
        """Add one line, commented with its sub-expression and the root it is computed for."""
        what = '%s in %s' % (node.key, self.context) if node is not None else self.context
        self.lines.append('%s  # %s' % (text, _comment(what)) if what else text)

    def root(self, n: ex.Node, context: str) -> Tuple[str, str]:
        """Return :meth:`node` of a root expression, its lines commented with ``context``."""
        self.context = context
        return self.node(n)

    def new(self) -> int:
        """Return a fresh variable number."""
        self.count += 1
        return self.count

    def node(self, n: ex.Node) -> Tuple[str, str]:
        """Return the variable names (at a, at b) holding the node's value."""
        hit = self.names.get(n.key)
        if hit is not None:
            return hit
        out = self._node(n)
        self.names[n.key] = out
        return out

    def _node(self, n: ex.Node) -> Tuple[str, str]:
        """Emit the lines computing ``n`` (its children first); return its names."""
        if isinstance(n, ex.Const):
            c = '(%r)' % float(n.value)
            return c, c
        if isinstance(n, ex.Var):
            if n.kind == 'param':
                c = 'th[r, %d]' % self.params[n.name]
                return c, c
            c = self.sig[n.name]
            return 'sa%d' % c, 'sb%d' % c
        j = self.new()
        a, b = 'n%da' % j, 'n%db' % j
        if isinstance(n, ex.Filter):
            ia, ib = self.node(n.arg)
            k = n.index
            if self.mode == 'point':
                self.emit('p[%d] = %s' % (k, ('%s / %r' % (ia, n.mu)) if n.init_input else '0.0'),
                          n)
                self.emit('%s = p[%d]' % (a, k), n)
                return a, a
            self.emit('e_, c0_, c1_ = foh_coefficients(%r, h)' % n.mu, n)
            self.emit('%s = pn[%d]' % (a, k), n)
            self.emit('%s = e_ * %s + c0_ * %s + c1_ * %s' % (b, a, ia, ib), n)
            self.emit('pn[%d] = %s' % (k, b), n)
            return a, b
        if isinstance(n, ex.Unary):
            ia, ib = self.node(n.arg)
            if n.op == 'neg':
                fa, fb = '(-%s)' % ia, '(-%s)' % ib
            elif n.op in ('abs', 'sign'):
                br = 'br%d' % j
                if self.mode == 'point':
                    self.emit('%s = np.sign(%s)' % (br, ia), n)
                else:
                    self.emit('%s = np.sign(%s + %s)' % (br, ia, ib), n)
                if n.op == 'sign':
                    fa = fb = br
                else:
                    fa, fb = '%s * %s' % (br, ia), '%s * %s' % (br, ib)
            else:
                fa, fb = 'np.%s(%s)' % (n.op, ia), 'np.%s(%s)' % (n.op, ib)
        elif isinstance(n, ex.Binary):
            la, lb = self.node(n.left)
            ra, rb = self.node(n.right)
            fa = '(%s %s %s)' % (la, n.op, ra)
            fb = '(%s %s %s)' % (lb, n.op, rb)
        else:
            raise TypeError(n)
        self.emit('%s = %s' % (a, fa), n)
        if self.mode == 'point':
            return a, a
        self.emit('%s = %s' % (b, fb), n)
        return a, b


def _indent(lines: List[str], depth: int) -> List[str]:
    pad = '    ' * depth
    return [pad + ln for ln in lines]


def _what(e: Equation, param: str = '') -> str:
    """Return the comment of an equation's output or one of its regressors."""
    if not param:
        return 'equation %s, output z' % e.name
    return 'equation %s, regressor of %s' % (e.name, param)


def _function(name: str, args: str, body: List[str]) -> List[str]:
    return ['', '', "@numba.njit(cache=True, error_model='numpy')",
            'def %s(%s):' % (name, args)] + _indent(body or ['pass'], 1)


def model_functions(model: Model) -> List[str]:
    """Return the generated source lines of a model's functions and constants."""
    m, n = len(model.equations), len(model.params)
    nsig, nf = len(model.signals), len(model.filters)
    pidx = {p: i for i, p in enumerate(model.params)}
    loads = ['sa%d = sa[%d]  # signal %s' % (c, c, _comment(s))
             for c, s in enumerate(model.signals)]
    loads += ['sb%d = sb[%d]  # signal %s' % (c, c, _comment(s))
              for c, s in enumerate(model.signals)]

    seg = _Gen(model, 'segment')
    stores = []
    for o, e in enumerate(model.equations):
        za, zb = seg.root(e.output, _what(e))
        stores += ['za[%d] = %s  # %s' % (o, za, _comment(_what(e))),
                   'zb[%d] = %s  # %s' % (o, zb, _comment(_what(e)))]
        for p, node in zip(e.params, e.regressors):
            a, b = seg.root(node, _what(e, p))
            stores += ['pa[%d, %d] = %s  # %s' % (o, pidx[p], a, _comment(_what(e, p))),
                       'pb[%d, %d] = %s  # %s' % (o, pidx[p], b, _comment(_what(e, p)))]
    point = _Gen(model, 'point')
    pstores = []
    for o, e in enumerate(model.equations):
        z, _ = point.root(e.output, _what(e))
        pstores.append('z[%d] = %s  # %s' % (o, z, _comment(_what(e))))
        for p, node in zip(e.params, e.regressors):
            a, _ = point.root(node, _what(e, p))
            pstores.append('phi[%d, %d] = %s  # %s' % (o, pidx[p], a, _comment(_what(e, p))))
    switch = []
    sw = _Gen(model, 'point')
    for k, arg in enumerate(model.switching):
        va, _ = sw.root(arg, 'switching argument %d: %s' % (k, arg.key))
        switch += sw.lines + ['x[%d] = %s  # switching argument %d: %s'
                              % (k, va, k, _comment(arg.key))]
        sw.lines = []
    phys = _Gen(model, 'point')
    pout = []
    for j, (name, node) in enumerate(model.physical.items()):
        a, _ = phys.root(node, 'physical parameter %s = %s' % (name, node.key))
        pout.append('out[r, %d] = %s  # %s' % (j, a, _comment(name)))

    interp = np.array([_MODES[model.interpolation.get(s, 'linear')] for s in model.signals])
    lines = ['NSIG = %d' % nsig, 'NF = %d' % nf, 'N = %d' % n, 'M = %d' % m,
             'NSW = %d' % len(model.switching), 'NPIECES = %d' % (len(model.switching) + 1),
             'INTERP = np.array(%r, dtype=np.int64)  # per signal: linear 0, hold 1, auto 2'
             % (interp.tolist(),),
             'LINEAR, HOLD, AUTO = %d, %d, %d'
             % (sampleloop.LINEAR, sampleloop.HOLD, sampleloop.AUTO)]
    for part, (offset, _) in sampleloop.layout(nsig, nf, n, m).items():
        lines.append('O_%s = %d' % (part.upper(), offset))
    lines += _function('pieces', 'sa, sb, h, pn, pa, pb, za, zb', loads + seg.lines + stores)
    lines += _function('pieces_run', 'starts, ends, h, pn, phi, z',
                       ['# pieces over a sequence: phi[j], z[j] at the end of piece j - 1 -> j',
                        "pa = np.zeros((M, N))  # regressors at the pieces' starts (unused)",
                        "za = np.zeros(M)  # outputs at the pieces' starts (unused)",
                        'for j in range(1, starts.shape[0] + 1):',
                        '    pieces(starts[j - 1], ends[j - 1], h, pn, pa, phi[j], za, z[j])'])
    lines += _function('initialize', 'v0, p, z, phi',
                       ['sa%d = v0[%d]  # signal %s' % (c, c, _comment(s))
                        for c, s in enumerate(model.signals)] + point.lines + pstores)
    lines += _function('switch_values', 's, x',
                       ['sa%d = s[%d]  # signal %s' % (c, c, _comment(sig))
                        for c, sig in enumerate(model.signals)] + switch
                       if switch else [])
    lines += _function('physical', 'th, out',
                       ['for r in range(th.shape[0]):'] + _indent(phys.lines + pout or ['pass'],
                                                                  1))
    return lines


def _package_sources(module: str) -> str:
    """
    Return the text of every module beside the law step's (the helpers it calls).

    numba links a cached function with the compiled code of the functions it calls
    (:mod:`.laws.robust`, say) and does not see when only those change: the kernel's
    hash covers them, so a change there compiles a new kernel.
    """
    path = getattr(sys.modules.get(module), '__file__', None)
    if not path:
        return ''
    return ''.join(p.read_text() for p in sorted(Path(path).parent.glob('*.py')))


def source(model: Model, law_step: Callable, switching: bool = False,
           signals: bool = False) -> str:
    """
    Python source of the kernel module of ``model`` with the law step ``law_step``.

    ``switching``: the step takes the switching arguments too (``Law.switching``);
    ``signals``: the step takes the sample's measured values too (``Law.signals``).
    """
    fn = getattr(law_step, 'py_func', law_step)
    try:
        law_text = inspect.getsource(fn) + _package_sources(fn.__module__)
    except (OSError, TypeError):
        law_text = fn.__qualname__
    law_hash = hashlib.sha256(law_text.encode()).hexdigest()[:16]
    loop = inspect.getsource(sampleloop.advance)
    lines = [
        '# Generated by tcs_identifier.core.kernel for model %r; do not edit.'
        % _comment(model.name),
        '# Model functions first; then the sample loop copied from tcs_identifier/core/'
        'sampleloop.py.',
        '# Law step: %s.%s (source hash %s).' % (fn.__module__, fn.__name__, law_hash),
        'import numba',
        'import numpy as np',
        'from tcs_identifier.core.filters import foh_coefficients',
        'from tcs_identifier.core.identifiability import BLOCKS, gram_piece',
        'from %s import %s as law_step' % (fn.__module__, fn.__name__),
        '',
    ]
    lines += model_functions(model)
    extra = ('xa, xb, last, ' if switching else '') + ('v, ' if signals else '')
    lines += _function('law_call', 'h, pa, pb, za, zb, xa, xb, last, v, ls, lp, adapt',
                       ['law_step(h, pa, pb, za, zb, %sls, lp, adapt)  # the step of the law'
                        % extra])
    lines += ['', '', "@numba.njit(cache=True, error_model='numpy')"]
    return '\n'.join(lines) + '\n' + loop


def environment_tag() -> str:
    """
    Name the numeric environment a compiled kernel belongs to (numba, numpy, scipy versions).

    numba's cache checks the source and its own version, not what the machine code links
    to: a kernel compiled where scipy provides LAPACK and loaded where it does not ends the
    process (``numba_fatal_error``).  One cache folder per environment keeps them apart.
    """
    try:
        scipy = metadata.version('scipy')
    except metadata.PackageNotFoundError:
        scipy = 'none'
    return 'numba%s-numpy%s-scipy%s' % (numba.__version__, np.__version__, scipy)


def cache_dir() -> Path:
    """Folder for generated kernel sources (and numba's cache next to them)."""
    env = os.environ.get('TCS_KERNEL_CACHE')
    if env:
        return Path(env) / environment_tag()
    base = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return Path(base) / 'tcs_identifier' / 'kernels' / environment_tag()


def compile_kernel(model: Model, law_step: Callable, switching: bool = False,
                   signals: bool = False) -> ModuleType:
    """Return the kernel module (``advance``, ``initialize``, ``physical``, ...) of a model."""
    return load_generated(source(model, law_step, switching, signals), 'tcs_kernel')


def loaded() -> int:
    """Return how many generated modules this process has imported (once per source)."""
    return len(_LOADED)


def load_generated(src: str, prefix: str) -> ModuleType:
    """
    Import generated source as a module, once per process, from a file in :func:`cache_dir`.

    The file name is a hash of the source, so numba's on-disk cache (``cache=True``) next
    to it spares later processes the compilation.
    """
    key = hashlib.sha256(src.encode()).hexdigest()[:20]
    mod = _LOADED.get(key)
    if mod is not None:
        return mod
    name = '%s_%s' % (prefix, key)
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / ('%s.py' % name)
        if not path.is_file() or path.read_text() != src:
            tmp = path.with_suffix('.tmp%d' % os.getpid())
            tmp.write_text(src)
            os.replace(tmp, path)
    except OSError:
        folder = Path(tempfile.mkdtemp(prefix='tcs_kernels_'))
        path = folder / ('%s.py' % name)
        path.write_text(src)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    _LOADED[key] = mod
    return mod
