"""
Compile a model into one numba kernel that steps filters, law and Gram window over samples.

The identifier's whole per-sample work -- split each sample interval where an
``abs``/``sign`` argument crosses zero, interpolate the signals (linear / hold / auto),
evaluate the filter inputs, step the filters (35) exactly for that input, evaluate
regressors and outputs at both ends of each piece, check them, take the law's step and
add the piece to the Gram window -- is one straight-line function per model, generated
from the checked expression tree (never from the file's text: only whitelisted node
types become code) and compiled by numba.  The same kernel serves one sample (the ROS
node) and a million (a bag), so both give the same numbers, and fast.

Generated sources are written to a cache folder (``$TCS_KERNEL_CACHE``, default
``~/.cache/tcs_identifier/kernels``) and imported from there, so numba's on-disk cache
spares later processes the compilation.
"""

import hashlib
import importlib.util
import os
from pathlib import Path
import sys
import tempfile
from typing import Dict, List, Tuple

from . import expressions as ex
from .models import Model

_LOADED: Dict[str, object] = {}


class _Gen:
    """Emit straight-line code for the nodes of a model, each node once."""

    def __init__(self, model: Model, mode: str):
        self.model = model
        self.mode = mode             # 'segment' (values at both piece ends) or 'point'
        self.lines: List[str] = []
        self.names: Dict[str, Tuple[str, str]] = {}
        self.sig = {s: i for i, s in enumerate(model.signals)}
        self.params = {p: i for i, p in enumerate(model.params)}
        self.count = 0

    def emit(self, text: str) -> None:
        self.lines.append(text)

    def new(self) -> int:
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
                self.emit('p[%d] = %s' % (k, ('%s / %r' % (ia, n.mu)) if n.init_input else '0.0'))
                self.emit('%s = p[%d]' % (a, k))
                return a, a
            self.emit('e_, c0_, c1_ = foh_coefficients(%r, h)' % n.mu)
            self.emit('%s = pn[%d]' % (a, k))
            self.emit('%s = e_ * %s + c0_ * %s + c1_ * %s' % (b, a, ia, ib))
            self.emit('pn[%d] = %s' % (k, b))
            return a, b
        if isinstance(n, ex.Unary):
            ia, ib = self.node(n.arg)
            if n.op == 'neg':
                fa, fb = '(-%s)' % ia, '(-%s)' % ib
            elif n.op in ('abs', 'sign'):
                br = 'br%d' % j
                if self.mode == 'point':
                    self.emit('%s = np.sign(%s)' % (br, ia))
                else:
                    self.emit('%s = np.sign(%s + %s)' % (br, ia, ib))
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
        self.emit('%s = %s' % (a, fa))
        if self.mode == 'point':
            return a, a
        self.emit('%s = %s' % (b, fb))
        return a, b


def _indent(lines, depth):
    pad = '    ' * depth
    return [pad + ln for ln in lines]


def _switch_code(model: Model) -> List[str]:
    """Zero crossings of each switching argument between samples i and i+1."""
    out = []
    sig = {s: i for i, s in enumerate(model.signals)}
    for arg in model.switching:
        for end, row in (('0', 'i'), ('1', 'i + 1')):
            g = _Gen(model, 'point')
            g.sig = sig
            va, _ = g.node(arg)
            body = ['sa%d = v[%s, %d]' % (c, row, c) for c in sorted(sig.values())]
            out += body + g.lines + ['x%s = %s' % (end, va)]
        out += ['if x0 * x1 < 0.0:',
                '    f = x0 / (x0 - x1)',
                '    if f > 1e-12 and f < 1.0 - 1e-12:',
                '        fr[cnt] = f',
                '        cnt += 1']
    return out


def source(model: Model, law_module: str, law_function: str) -> str:
    """Python source of the kernel for ``model`` with the given law step function."""
    m, n = len(model.equations), len(model.params)
    nsig, nf = len(model.signals), len(model.filters)
    pidx = {p: i for i, p in enumerate(model.params)}
    npieces = len(model.switching) + 1
    modes = {model.signals.index(s): mode for s, mode in model.interpolation.items()
             if mode != 'linear' and s in model.signals}

    seg = _Gen(model, 'segment')
    stores = []
    for o, e in enumerate(model.equations):
        za, zb = seg.node(e.output)
        stores += ['za[q, %d] = %s' % (o, za), 'zb[q, %d] = %s' % (o, zb)]
        for p, node in zip(e.params, e.regressors):
            a, b = seg.node(node)
            stores += ['phia[q, %d, %d] = %s' % (o, pidx[p], a),
                       'phib[q, %d, %d] = %s' % (o, pidx[p], b)]
    point = _Gen(model, 'point')
    pstores = []
    for o, e in enumerate(model.equations):
        z, _ = point.node(e.output)
        pstores.append('z[%d] = %s' % (o, z))
        for p, node in zip(e.params, e.regressors):
            a, _ = point.node(node)
            pstores.append('phi[%d, %d] = %s' % (o, pidx[p], a))

    hold = []
    for c in range(nsig):
        mode = modes.get(c, 'linear')
        if mode == 'hold':
            hold.append('hold%d = True' % c)
        elif mode == 'auto':
            hold += ['before = v[i - 1, %d] if i > 0 else (prev[%d] if has_prev else np.nan)'
                     % (c, c),
                     'hold%d = v[i, %d] != v[i + 1, %d] and before == v[i, %d]' % (c, c, c, c)]
        else:
            hold.append('hold%d = False' % c)
    interp = []
    for c in range(nsig):
        interp += [
            'if hold%d or fa == 0.0:' % c,
            '    sa%d = v[i, %d]' % (c, c),
            'else:',
            '    sa%d = v[i, %d] + fa * (v[i + 1, %d] - v[i, %d])' % (c, c, c, c),
            'if hold%d:' % c,
            '    sb%d = v[i, %d]' % (c, c),
            'elif fb == 1.0:',
            '    sb%d = v[i + 1, %d]' % (c, c),
            'else:',
            '    sb%d = v[i, %d] + fb * (v[i + 1, %d] - v[i, %d])' % (c, c, c, c),
        ]

    lines = [
        '# Generated by tcs_identifier.core.kernel for model %r (%s); do not edit.'
        % (model.name, model.source),
        'import numba',
        'import numpy as np',
        'from tcs_identifier.core.filters import foh_coefficients',
        'from tcs_identifier.core.identifiability import gram_piece',
        'from %s import %s as law_piece' % (law_module, law_function),
        '',
        '',
        "@numba.njit(cache=True, error_model='numpy')",
        'def initialize(v0, p, z, phi):',
    ]
    lines += _indent(['sa%d = v0[%d]' % (c, c) for c in range(nsig)] + point.lines + pstores
                     + ['return 0'], 1)
    body = [
        'K = t.shape[0] - 1',
        'fr = np.empty(%d)' % (npieces + 1),
        'hs = np.empty(%d)' % npieces,
        'phia = np.zeros((%d, %d, %d))' % (npieces, m, n),
        'phib = np.zeros((%d, %d, %d))' % (npieces, m, n),
        'za = np.zeros((%d, %d))' % (npieces, m),
        'zb = np.zeros((%d, %d))' % (npieces, m),
        'pn = np.empty(%d)' % max(nf, 1),
        'for i in range(K):',
        '    ti = t[i]',
        '    tj = t[i + 1]',
        '    hi = tj - ti',
    ]
    body += _indent(hold, 1)
    body += _indent(['fr[0] = 0.0', 'cnt = 1'] + _switch_code(model), 1)
    body += _indent([
        '# sort the crossings, drop near-duplicates',
        'for a_ in range(2, cnt):',
        '    x_ = fr[a_]',
        '    b_ = a_ - 1',
        '    while b_ >= 1 and fr[b_] > x_:',
        '        fr[b_ + 1] = fr[b_]',
        '        b_ -= 1',
        '    fr[b_ + 1] = x_',
        'u_ = 1',
        'for a_ in range(1, cnt):',
        '    if fr[a_] - fr[u_ - 1] >= 1e-12:',
        '        fr[u_] = fr[a_]',
        '        u_ += 1',
        'cnt = u_',
        'fr[cnt] = 1.0',
        'for k_ in range(%d):' % nf,
        '    pn[k_] = p[k_]',
        'for q in range(cnt):',
        '    fa = fr[q]',
        '    fb = fr[q + 1]',
        '    ta = ti if fa == 0.0 else ti + fa * hi',
        '    tb = tj if fb == 1.0 else ti + fb * hi',
        '    h = tb - ta',
        '    hs[q] = h',
    ], 1)
    body += _indent(interp + seg.lines + stores, 2)
    body += _indent([
        'for q in range(cnt):',
        '    if not (np.all(np.isfinite(phia[q])) and np.all(np.isfinite(phib[q]))',
        '            and np.all(np.isfinite(za[q])) and np.all(np.isfinite(zb[q]))):',
        '        return i',
        'for q in range(cnt):',
        '    law_piece(hs[q], phia[q], phib[q], za[q], zb[q], ls, lp, adapt)',
        '    gram_piece(hs[q], phia[q], phib[q], gb, gd, gc, glen)',
        'for k_ in range(%d):' % nf,
        '    p[k_] = pn[k_]',
        'for k_ in range(%d):' % n,
        '    out_theta[i, k_] = ls[k_]',
        'for o_ in range(%d):' % m,
        '    out_zhat[i, o_] = ls[%d + o_]' % n,
        '    out_e[i, o_] = ls[%d + o_] - zb[cnt - 1, o_]' % n,
        '    last_z[o_] = zb[cnt - 1, o_]',
        '    for k_ in range(%d):' % n,
        '        last_phi[o_, k_] = phib[cnt - 1, o_, k_]',
    ], 1)
    body.append('return K')
    phys = _Gen(model, 'point')
    pout = []
    for j, node in enumerate(model.physical.values()):
        a, _ = phys.node(node)
        pout.append('out[r, %d] = %s' % (j, a))
    lines += [
        '',
        '',
        "@numba.njit(cache=True, error_model='numpy')",
        'def physical(th, out):',
        '    for r in range(th.shape[0]):',
    ]
    lines += _indent(phys.lines + pout or ['pass'], 2)
    lines += ['    return 0']
    lines += [
        '',
        '',
        "@numba.njit(cache=True, error_model='numpy')",
        'def advance(t, v, prev, has_prev, p, ls, lp, adapt, gb, gd, gc, glen, out_theta, '
        'out_e, out_zhat, last_phi, last_z):',
    ]
    lines += _indent(body, 1)
    return '\n'.join(lines) + '\n'


def cache_dir() -> Path:
    """Folder for generated kernel sources (and numba's cache next to them)."""
    env = os.environ.get('TCS_KERNEL_CACHE')
    if env:
        return Path(env)
    base = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return Path(base) / 'tcs_identifier' / 'kernels'


def compile_kernel(model: Model, law_module: str, law_function: str):
    """Return the generated module (``initialize``, ``advance``, ``physical``) for a model."""
    return load_generated(source(model, law_module, law_function), 'tcs_kernel')


def load_generated(src: str, prefix: str):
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
