"""The numba kernel of the synthetic FlySight jump: fixed-step RK4 of a point-mass jumper in the
vertical plane under the specific force of :mod:`chute.flysight.synth.generate` (see there).

Parameters come in one float array ``p`` (built by ``generate_jump``); ``p[9]``, the time of full
inflation, is written by the integrator when Sigma reaches Sigma_f; ``p[23]`` is the relative
growth of the drag area over early pressurization (0: the IPM's constant Sigma0); ``p[24]``
(``tau_cd``) and ``p[25]`` (``surge_frac``) the transition to glide after full inflation (``tau_cd``
0: the drag area relaxes from Sigma_f to the glide's with ``tau_glide``, the default
population's).
"""

from __future__ import annotations

import math

import numpy as np


def _kernel():
    """Compile (or load from numba's cache) and return the integrator."""
    import numba

    return _integrate_kernel(numba, _accel_kernel(numba))


def _accel_kernel(numba):
    """The compiled specific force of the jumper at one instant (``accel``).

    ``accel(t, u, w, h, sig, p, out)``: time [s], horizontal and vertical (down) velocity [m/s],
    height [m], the slider-descent drag area [m^2] and the parameters ``p``; writes the specific
    force ``(fx, fz)`` [m/s^2] in ``out`` and returns the canopy's drag area in use [m^2].
    """

    @numba.njit(cache=True)
    def accel(t, u, w, h, sig, p, out):
        # p: see _params(); returns specific force (fx, fz) in out, and the drag area in use.
        mass = p[0]
        cda_j = p[1]
        cda_pc = p[2]
        t_pc = p[3]
        t_ls = p[4]
        t_ep = p[5]
        sigma0 = p[6]
        t_full = p[9]
        snatch_a = p[10]
        snatch_d = p[11]
        hdip_a = p[12]
        hdip_d = p[13]
        dip_depth = p[14]
        dip_at = p[15]
        dip_w = p[16]
        osc_rel = p[17]
        osc_f = p[18]
        sig_gl = p[19]
        gr = p[20]
        tau_gl = p[21]
        rho = 1.225 * (1.0 - 2.25577e-5 * h) ** 4.2559
        vv = math.sqrt(u * u + w * w)
        q = 0.5 * rho * vv / mass  # times area times velocity component gives force / m
        area_c = 0.0
        lift = 0.0
        if t >= t_ls:
            if t < t_ls + t_ep:
                x = (t - t_ls - dip_at) / dip_w
                grow = 1.0 + p[23] * (t - t_ls) / t_ep
                area_c = sigma0 * grow * (1.0 - dip_depth * math.exp(-0.5 * x * x))
            elif t_full < 0.0 or t < t_full:
                area_c = sig
            elif p[24] <= 0.0:
                e = math.exp(-(t - t_full) / tau_gl)
                area_c = sig_gl + (sig - sig_gl) * e
                lift = gr * sig_gl * (1.0 - e)
            else:
                # the canopy begins to fly: C_D falls from its full-inflation value within
                # tau_cd (p[24]) while lift builds; the flying canopy's force coefficient starts
                # at surge_frac (p[25]) of the steady glide's (surge, jumper swinging under) and
                # settles to it over tau_glide (a smooth step: brakes set, the swing damped)
                e1 = math.exp(-(t - t_full) / p[24])
                x = min((t - t_full) / tau_gl, 1.0)
                fly = sig_gl * (p[25] + (1.0 - p[25]) * x * x * (3.0 - 2.0 * x))
                area_c = fly + (sig - fly) * e1
                lift = gr * fly * (1.0 - e1)
            osc_end = t_full + 4.0 * tau_gl if p[24] <= 0.0 else t_full + 4.0 * p[24] + 1.0
            if t_full < 0.0 or t < osc_end:
                area_c *= 1.0 + osc_rel * math.sin(2.0 * math.pi * osc_f * (t - t_ls))
        area = cda_j + area_c
        jerk = 0.0
        if t_pc <= t < t_ls:
            area += cda_pc
            # pilot chute and bag lift: three short jerks along -V before line stretch
            for m in range(3):
                tj = t_pc + (m + 0.5) * (t_ls - t_pc) / 3.0
                x = (t - tj) / 0.015
                if -4.0 < x < 4.0:
                    jerk += p[22] * math.exp(-0.5 * x * x)
        fx = -q * area * u + q * lift * w
        fz = -q * area * w - q * lift * u
        if jerk > 0.0 and vv > 0.0:
            fx -= jerk * u / vv
            fz -= jerk * w / vv
        if t_ls <= t < t_ls + snatch_d and vv > 0.0:
            s = snatch_a * math.sin(math.pi * (t - t_ls) / snatch_d)
            fx -= s * u / vv
            fz -= s * w / vv
        if t_ls <= t < t_ls + hdip_d:
            fx -= hdip_a * math.sin(2.0 * math.pi * (t - t_ls) / hdip_d)
        out[0] = fx
        out[1] = fz
        return area_c

    return accel


def _integrate_kernel(numba, accel):
    """The compiled fixed-step RK4 integrator (``integrate``) over the compiled ``accel``.

    ``integrate(p, u0, w0, h0, t0, t_end, dt, k, sigma_f, g)`` returns the samples
    ``(t [s], u [m/s], w [m/s], h [m], fx [m/s^2], fz [m/s^2], sigma [m^2])``; it writes the time
    of full inflation [s] in ``p[9]``.
    """

    @numba.njit(cache=True)
    def integrate(p, u0, w0, h0, t0, t_end, dt, k, sigma_f, g):
        n = int((t_end - t0) / dt) + 1
        ts = np.empty(n)
        us = np.empty(n)
        ws = np.empty(n)
        hs = np.empty(n)
        fxs = np.empty(n)
        fzs = np.empty(n)
        sg = np.empty(n)
        u, w, h = u0, w0, h0
        # slider descent starts from the early-pressurization drag area at its end, growing at
        # its rate (p[23]: relative growth over t_ep; 0 = the IPM's constant Sigma0 at rest)
        sig, dsig = p[6] * (1.0 + p[23]), p[6] * p[23] / max(p[5], 1e-9)
        t_sd = p[4] + p[5]
        out = np.empty(2)
        a1 = np.empty(2)
        for i in range(n):
            t = t0 + i * dt
            sd = t >= t_sd and p[9] < 0.0
            ac = accel(t, u, w, h, sig, p, out)
            ts[i], us[i], ws[i], hs[i] = t, u, w, h
            fxs[i], fzs[i], sg[i] = out[0], out[1], ac
            # RK4 on (u, w, h, sigma, dsigma)
            k1u, k1w, k1h = out[0], out[1] + g, -w
            v2 = u * u + w * w
            k1s, k1d = (dsig, k * v2) if sd else (0.0, 0.0)
            accel(t + 0.5 * dt, u + 0.5 * dt * k1u, w + 0.5 * dt * k1w, h, sig, p, a1)
            u2, w2 = u + 0.5 * dt * k1u, w + 0.5 * dt * k1w
            k2u, k2w, k2h = a1[0], a1[1] + g, -w2
            k2s, k2d = (dsig + 0.5 * dt * k1d, k * (u2 * u2 + w2 * w2)) if sd else (0.0, 0.0)
            u3, w3 = u + 0.5 * dt * k2u, w + 0.5 * dt * k2w
            accel(t + 0.5 * dt, u3, w3, h, sig, p, a1)
            k3u, k3w, k3h = a1[0], a1[1] + g, -w3
            k3s, k3d = (dsig + 0.5 * dt * k2d, k * (u3 * u3 + w3 * w3)) if sd else (0.0, 0.0)
            u4, w4 = u + dt * k3u, w + dt * k3w
            accel(t + dt, u4, w4, h, sig, p, a1)
            k4u, k4w, k4h = a1[0], a1[1] + g, -w4
            k4s, k4d = (dsig + dt * k3d, k * (u4 * u4 + w4 * w4)) if sd else (0.0, 0.0)
            u += dt / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u)
            w += dt / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w)
            h += dt / 6.0 * (k1h + 2 * k2h + 2 * k3h + k4h)
            if sd:
                sig += dt / 6.0 * (k1s + 2 * k2s + 2 * k3s + k4s)
                dsig += dt / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d)
                if sig >= sigma_f:
                    sig = sigma_f
                    p[9] = t + dt  # full inflation
        return ts, us, ws, hs, fxs, fzs, sg

    return integrate


_INTEGRATE = None


def integrator():
    """The compiled RK4 integrator (compiled once per process)."""
    global _INTEGRATE
    if _INTEGRATE is None:
        _INTEGRATE = _kernel()
    return _INTEGRATE
