"""Independent reference values for examples/src/stats.rs tests (stdlib only: no scipy/statsmodels on the machine)."""
import math, itertools
Z = 1.959963984540054

def wilson(s, n):
    p = s / n; z2 = Z * Z
    c = (2 * s + z2) / (2 * (n + z2))                       # textbook form (Newcombe 1998a eq. 3.0)
    h = Z * math.sqrt(z2 + 4 * s * (1 - p)) / (2 * (n + z2))
    return p, max(0.0, c - h), min(1.0, c + h)

def newcombe10(e, f, g, h):
    n = e + f + g + h
    p1, l1, u1 = wilson(e + f, n); p2, l2, u2 = wilson(e + g, n)
    A = (e + f) * (g + h) * (e + g) * (f + h); B = e * h - f * g
    C = B - n / 2 if B > n / 2 else (B if B < 0 else 0)
    phi = 0 if A == 0 else C / math.sqrt(A)
    d = p1 - p2
    lo = d - math.sqrt((p1 - l1) ** 2 - 2 * phi * (p1 - l1) * (u2 - p2) + (u2 - p2) ** 2)
    hi = d + math.sqrt((p2 - l2) ** 2 - 2 * phi * (p2 - l2) * (u1 - p1) + (u1 - p1) ** 2)
    return d, lo, hi

def mcnemar_exact(b, c):
    m = b + c
    if m == 0: return 1.0
    k = min(b, c)
    return min(1.0, 2 * sum(math.comb(m, i) for i in range(k + 1)) / 2 ** m)

def ranks_abs(d):
    d = [x for x in d if x != 0]
    a = sorted(abs(x) for x in d)
    r = {}
    for v in set(a):
        idx = [i + 1 for i, x in enumerate(a) if x == v]
        r[v] = sum(idx) / len(idx)
    return d, r, a

def wilcoxon_exact_bruteforce(d):
    d, r, a = ranks_abs(d)
    n = len(d); wp = sum(r[abs(x)] for x in d if x > 0); t = min(wp, n * (n + 1) / 2 - wp)
    cnt = sum(1 for signs in itertools.product([0, 1], repeat=n) if sum(k + 1 for k in range(n) if signs[k]) <= t)
    return min(1.0, 2 * cnt / 2 ** n)

def wilcoxon_normal(d):
    d, r, a = ranks_abs(d)
    n = len(d); wp = sum(r[abs(x)] for x in d if x > 0)
    ties = sum(a.count(v) ** 3 - a.count(v) for v in set(a))
    mean = n * (n + 1) / 4; var = n * (n + 1) * (2 * n + 1) / 24 - ties / 48
    diff = wp - mean
    z = 0 if diff == 0 else abs(abs(diff) - 0.5) / math.sqrt(var)
    return math.erfc(z / math.sqrt(2))

for s, n in [(81, 263), (15, 148), (0, 20), (1, 29), (29, 40), (0, 10), (10, 10), (1, 1)]:
    print("wilson", s, n, ["%.17g" % v for v in wilson(s, n)])
for t in [(59, 6, 16, 80), (1, 1, 7, 12), (5, 0, 0, 5), (10, 0, 0, 0)]:
    print("newcombe10", t, ["%.17g" % v for v in newcombe10(*t)])
for b, c in [(6, 16), (6, 1), (0, 5), (3, 3), (120, 80)]:
    print("mcnemar", b, c, "%.17g" % mcnemar_exact(b, c))
darwin = [6, 8, 14, 16, 23, 24, 28, 29, 41, -48, 49, 56, 60, -67, 75]
print("wilcoxon exact darwin", "%.17g" % wilcoxon_exact_bruteforce(darwin))
tied = [1.5, -0.5, 2.0, 2.0, -2.0, 3.0, 0.0, 0.5, 4.0, 1.5, -1.0, 2.5]
print("wilcoxon normal tied", "%.17g" % wilcoxon_normal(tied))
big = [((i * 37) % 29 - 9) * 0.25 + 0.1 * (i % 3) for i in range(40)]
print("wilcoxon normal n=40", "%.17g" % wilcoxon_normal(big), "ties:", len(set(abs(x) for x in big if x)) < len([x for x in big if x]))
for x in [0.5, 1.9, 2.0, 2.5, 4.0, 8.0]:
    print("erfc", x, "%.17g" % math.erfc(x))

# --- SplitMix64 + percentile bootstrap port (independent re-implementation of the Rust logic) ---
M = (1 << 64) - 1
class SplitMix64:
    def __init__(self, seed): self.s = seed & M
    def next(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & M
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
        return z ^ (z >> 31)
    def below(self, n): return (self.next() * n) >> 64

def q7(v, p):
    h = p * (len(v) - 1); i = int(math.floor(h))
    return v[i] + (h - i) * (v[i + 1] - v[i]) if i + 1 < len(v) else v[i]

def median(v):
    v = sorted(v); n = len(v)
    return v[n // 2] if n % 2 else v[n // 2 - 1] * 0.5 + v[n // 2] * 0.5

def boot(values, seed, stat):
    r = SplitMix64(seed); out = []
    for _ in range(2000):
        out.append(stat([values[r.below(len(values))] for _ in values]))
    out.sort()
    return q7(out, 0.025), q7(out, 0.975)

r = SplitMix64(1234567); print("splitmix64(1234567)", [r.next() for _ in range(5)])
vals = [3.1, 4.1, 5.9, 2.6, 5.3, 5.8, 9.7, 9.3, 2.3, 8.4, 6.2, 6.4]
mean = lambda v: sum(v) / len(v)
print("boot mean seed 42", ["%.17g" % x for x in boot(vals, 42, mean)])
print("boot median seed 42", ["%.17g" % x for x in boot(vals, 42, median)])
