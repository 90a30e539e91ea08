"""Covariances of least-squares estimates (shipman.analysis.least_squares)."""

import numpy as np

from shipman.analysis.least_squares import cluster_robust_covariance


def _regression(rng, G=12, n=200, cluster_sd=1.0, noise_sd=0.3):
    """y = 0.5 + 2 x + u_g + e: a shared offset per cluster (one log's wind, its day's
    current) makes the rows of a cluster correlated; x varies within each cluster and
    between them."""
    g = np.repeat(np.arange(G), n)
    x = rng.normal(size=G)[g] + rng.normal(size=G * n)
    y = 0.5 + 2.0 * x + rng.normal(scale=cluster_sd, size=G)[g] + rng.normal(scale=noise_sd, size=G * n)
    J = np.column_stack([np.ones_like(x), x])
    theta = np.linalg.lstsq(J, y, rcond=None)[0]
    return J, y - J @ theta, g, theta


def test_cluster_robust_errors_match_the_scatter_where_plain_ones_are_far_too_small():
    """Monte Carlo: the scatter of the estimates over 400 data sets against the quoted
    errors.  Plain s^2 (J^T J)^-1 understates the intercept's by about 10x here; the
    cluster-robust one is within 25 %."""
    rng = np.random.default_rng(7)
    est, cr, plain = [], [], []
    for _ in range(400):
        J, r, g, theta = _regression(rng)
        est.append(theta)
        cr.append(np.sqrt(np.diag(cluster_robust_covariance(J, r, g))))
        s2 = r @ r / (r.size - 2)
        plain.append(np.sqrt(np.diag(s2 * np.linalg.inv(J.T @ J))))
    scatter = np.std(est, axis=0)
    assert np.all(np.abs(np.median(cr, axis=0) / scatter - 1) < 0.25), (np.median(cr, axis=0), scatter)
    assert np.median(plain, axis=0)[0] < 0.2 * scatter[0]


def test_cluster_robust_covariance_without_correlation_is_the_plain_one():
    rng = np.random.default_rng(3)
    J, r, g, _ = _regression(rng, G=40, n=50, cluster_sd=0.0)
    s2 = r @ r / (r.size - 2)
    plain = s2 * np.linalg.inv(J.T @ J)
    cr = cluster_robust_covariance(J, r, g)
    assert np.allclose(np.sqrt(np.diag(cr)), np.sqrt(np.diag(plain)), rtol=0.35)
    # one cluster: no between-cluster information, the score sum is zero at the optimum
    one = cluster_robust_covariance(J, r, np.zeros(r.size, int))
    assert np.allclose(one, 0.0, atol=1e-12 * np.abs(plain).max())
