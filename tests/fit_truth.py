"""wmr-fit's fitted parameters against the truth of a synthetic log (used by tests/fit_test.sh)."""


def near(f, want, tol, zmax=3.0):
    """True when every parameter of want (name -> true value) in fit.json f is within its relative
    tolerance tol(name) of the truth and within zmax sandwich standard errors of it; prints each."""
    got = {p["name"]: p for p in f["parameters"]}
    ok = True
    for n, v in want.items():
        p = got[n]
        rel = abs(p["fitted"] - v) / v
        z = abs(p["fitted"] - v) / p["std_error_robust"]
        ok = ok and rel <= tol(n) and z <= zmax
        print("    %-14s fitted %.8g, relative error %.3f %%, %.2f robust standard errors" % (n, p["fitted"], 100 * rel, z))
    return ok
