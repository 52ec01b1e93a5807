"""An independent float64 reference of the atmosphere's sky (docs/formulas.md, section 13).

Written apart from the shaders and sharing none of their choices: no LUT parametrisation,
no Hillaire approximation. Single scattering is integrated by brute force for every
sample: ``view_steps`` midpoint steps along the view ray and, at each of them,
``sun_steps`` steps towards the sun. Multiple scattering is solved by orders of
scattering (``orders``, from the second up) on a float64 grid of the radiance field,
which depends only on (altitude, sun cosine, view cosine, azimuth from the sun) for a
spherical planet: each order's source is the phase-weighted integral of the previous
order's radiance over the sphere (quadrature rows normalised, so each scattering keeps
its energy), each order's radiance that source integrated along every grid ray; where
a grid ray meets the ground, it sees the ground lit by the sun (order 1) and by the
previous order's light falling on it (each next order). A view ray that meets the ground
sees it lit by the sun and by the sky: the sky's irradiance there is this reference's
own radiance seen from the ground, integrated over the hemisphere (``ground_integral``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

OZONE_PEAK, OZONE_HALF_WIDTH = 25e3, 15e3
CHUNK = 1 << 15  # sample points a batch, so the sun march fits in memory
_INTEGRALS = {}  # density integrals by geometry and rays: shared by models of one planet
# The sky's irradiance on the ground is integrated at sun cosines on a grid of this
# spacing and interpolated between them (cubic, four nodes): it is smooth in the sun's
# cosine, and a view's ground points each need it at their own.
GROUND_NODE_SPACING = 1.0 / 256.0
_GROUND_NODES = {}  # (air, quadrature, multiple) -> (the orders' solution, {node: irradiance})


def rayleigh_phase(nu):
    """Rayleigh's phase function, 3 / (16 pi) (1 + nu^2)."""
    return 3.0 / (16.0 * np.pi) * (1.0 + nu * nu)


def mie_phase(nu, g):
    """Cornette-Shanks' phase function of asymmetry ``g``."""
    k = 3.0 / (8.0 * np.pi) * (1.0 - g * g) / (2.0 + g * g)
    return k * (1.0 + nu * nu) / (1.0 + g * g - 2.0 * g * nu) ** 1.5


class AtmosphereReference:
    """The sky of an atmosphere.Atmosphere, in float64."""

    def __init__(
        self,
        model,
        view_steps: int = 500,
        sun_steps: int = 200,
        ground_quadrature: tuple = (16, 32, 80, 50),
    ):
        self.model = model
        self.view_steps, self.sun_steps = view_steps, sun_steps
        # The ground's irradiance: Gauss-Legendre nodes in mu, azimuths over [0, pi], and
        # the view and sun steps of each of those directions' rays.
        self.ground_quadrature = tuple(ground_quadrature)
        self.R = float(model.planet_radius)
        self.H = float(model.atmosphere_height)
        on = {name: model.has(name) for name in ("rayleigh", "mie", "ozone")}
        self.beta_r = np.asarray(model.rayleigh_scattering, float) * on["rayleigh"]
        self.beta_m = float(model.mie_scattering) * on["mie"]
        self.beta_me = float(model.mie_extinction) * on["mie"]
        self.beta_o = np.asarray(model.ozone_absorption, float) * on["ozone"]
        self.multiple = None  # the grid solution, once solve_multiple has run

    # -- the medium ------------------------------------------------------------------------

    def densities(self, h):
        """Rayleigh, Mie and ozone densities (relative to their reference) at altitude h."""
        h = np.maximum(h, 0.0)
        m = self.model
        rayleigh = np.exp(-h / m.rayleigh_scale_height)
        mie = np.exp(-h / m.mie_scale_height)
        ozone = np.maximum(0.0, 1.0 - np.abs(h - OZONE_PEAK) / OZONE_HALF_WIDTH)
        return rayleigh, mie, ozone

    def extinction(self, h):
        """The extinction coefficient (..., 3) per metre at altitude h."""
        rayleigh, mie, ozone = self.densities(h)
        return (
            rayleigh[..., None] * self.beta_r
            + (mie * self.beta_me)[..., None]
            + ozone[..., None] * self.beta_o
        )

    # -- geometry (float64: r = R + h is exact enough here) --------------------------------

    def distance_to_top(self, h, mu):
        """The distance from altitude h (inside) to the top along cosine mu."""
        r = self.R + h
        top = self.R + self.H
        return -r * mu + np.sqrt(np.maximum(r * r * (mu * mu - 1.0) + top * top, 0.0))

    def hits_ground(self, h, mu):
        """True where the ray from altitude h along cosine mu meets the ground."""
        r = self.R + h
        return (mu < 0.0) & (r * r * (mu * mu - 1.0) + self.R * self.R >= 0.0)

    def distance_to_ground(self, h, mu):
        """The distance to the ground (where the ray meets it)."""
        r = self.R + h
        return -r * mu - np.sqrt(np.maximum(r * r * (mu * mu - 1.0) + self.R * self.R, 0.0))

    def altitude(self, h, mu, t):
        """The altitude at distance t along the ray from (h, mu)."""
        r = self.R + h
        return np.sqrt(r * r + t * t + 2.0 * r * mu * t) - self.R

    # -- transmittance -----------------------------------------------------------------------

    def density_integrals(self, h, mu, steps: int | None = None):
        """The integrals (..., 3) of the Rayleigh, Mie and ozone densities from altitude
        h to the top along cosine mu (metres), by ``sun_steps`` midpoint steps on
        t = d u^2; infinite where the ground is in the way."""
        steps = steps or self.sun_steps
        h, mu = np.broadcast_arrays(np.asarray(h, float), np.asarray(mu, float))
        m = self.model
        key = (self.R, self.H, m.rayleigh_scale_height, m.mie_scale_height, steps)
        key += (h.shape, hash(h.tobytes()), hash(mu.tobytes()))
        if key in _INTEGRALS:
            return _INTEGRALS[key]
        flat_h, flat_mu = h.ravel(), mu.ravel()
        out = np.empty((flat_h.size, 3))
        u = (np.arange(steps) + 0.5) / steps
        for start in range(0, flat_h.size, CHUNK):
            hh, mm = flat_h[start : start + CHUNK], flat_mu[start : start + CHUNK]
            d = self.distance_to_top(hh, mm)
            alt = self.altitude(hh[:, None], mm[:, None], d[:, None] * u * u)
            weight = 2.0 * u / steps
            for k, density in enumerate(self.densities(alt)):
                out[start : start + CHUNK, k] = d * (density @ weight)
            out[start : start + CHUNK][self.hits_ground(hh, mm)] = np.inf
        if len(_INTEGRALS) >= 8:
            _INTEGRALS.pop(next(iter(_INTEGRALS)))
        _INTEGRALS[key] = out.reshape(*h.shape, 3)
        return _INTEGRALS[key]

    def optical_depth(self, integrals):
        """The optical depth (..., 3) of density integrals (density_integrals)."""
        return (
            integrals[..., :1] * self.beta_r
            + integrals[..., 1:2] * self.beta_me
            + integrals[..., 2:3] * self.beta_o
        )

    def sun_share(self, h, mu_s):
        """The share of the sun's disc above the horizon at altitude h: a circular
        segment's area, exactly, for the disc's elevation above the ground's tangent."""
        h = np.asarray(h, float)
        dip = np.arctan2(np.sqrt(h * (2 * self.R + h)), self.R)  # the horizon below level
        elevation = np.arcsin(np.clip(mu_s, -1, 1)) + dip
        x = np.clip(elevation / self.model.sun_angular_radius, -1, 1)
        return 1.0 - (np.arccos(x) - x * np.sqrt(1 - x * x)) / np.pi

    def sun_transmittance(self, h, mu_s):
        """exp(-optical depth) towards the sun, times the share of its disc above the
        horizon; where the disc is partly hidden, the depth of the grazing ray."""
        h, mu_s = np.broadcast_arrays(np.asarray(h, float), np.asarray(mu_s, float))
        horizon = -np.sqrt(h * (2 * self.R + h)) / (self.R + h)
        share = self.sun_share(h, mu_s)
        grazing = np.maximum(mu_s, horizon + 1e-9 * (1 + np.abs(horizon)))
        with np.errstate(invalid="ignore"):  # inf * 0 for an effect left out
            integrals = self.density_integrals(h, grazing)
            depth = np.nan_to_num(self.optical_depth(integrals), nan=np.inf)
        return np.exp(-depth) * share[..., None]

    # -- the sky -------------------------------------------------------------------------------

    def _entry(self, directions):
        """Where each view ray starts in the atmosphere: (start points, h, mu, inside)."""
        m = self.model
        d = np.asarray(directions, float)
        h0 = float(m.altitude)
        eye = np.array([0.0, self.R + h0, 0.0])
        start = np.broadcast_to(eye, d.shape).copy()
        mu = d[:, 1].copy()
        h = np.full(len(d), h0)
        inside = np.ones(len(d), bool)
        if h0 > self.H:  # from space: move to where the ray enters, if it does
            r, top = self.R + h0, self.R + self.H
            disc = (r * mu) ** 2 - (r * r - top * top)
            inside = (mu < 0.0) & (disc >= 0.0)
            t_in = np.where(inside, -r * mu - np.sqrt(np.maximum(disc, 0.0)), 0.0)
            start = eye + t_in[:, None] * d
            h = np.where(inside, self.H, h0)
            mu = np.where(inside, np.clip(np.einsum("pc,pc->p", start, d) / top, -1, 1), mu)
        return start, h, mu, inside

    def sky(self, directions, sun, with_multiple: bool = True):
        """Radiance (N, 3) seen along each unit direction (N, 3), and the transmittance to
        the ray's end (N, 3), per unit sun irradiance times ``sun_irradiance``; the sun's
        disc is left out (the tests check its energy apart). A ray that meets the ground
        sees it lit by the sun and the sky: albedo / pi (T_sun mu_g + E_sky(mu_g))."""
        light, end = self._sky(directions, sun, with_multiple, lit_ground=True)
        return light * self.model.sun_irradiance, end

    def _sky(self, directions, sun, with_multiple: bool, lit_ground: bool):
        """sky()'s radiance per unit sun irradiance; the ground black unless ``lit_ground``."""
        m = self.model
        d = np.asarray(directions, float)
        sun = np.asarray(sun, float)
        start, h, mu, inside = self._entry(d)
        ground = self.hits_ground(h, mu) & inside
        t_max = np.where(ground, self.distance_to_ground(h, mu), self.distance_to_top(h, mu))
        t_max = np.where(inside, t_max, 0.0)
        steps = self.view_steps
        u = (np.arange(steps) + 0.5) / steps
        t = t_max[:, None] * u * u  # (N, V)
        dt = t_max[:, None] * 2.0 * u / steps
        h_t = self.altitude(h[:, None], mu[:, None], t)
        points = start[:, None, :] + t[..., None] * d[:, None, :]
        mu_s = np.clip(np.einsum("pvc,c->pv", points, sun) / (self.R + h_t), -1.0, 1.0)
        sigma = self.extinction(h_t)  # (N, V, 3)
        step_depth = sigma * dt[..., None]
        before = np.cumsum(step_depth, axis=1) - 0.5 * step_depth
        through = np.exp(-before)
        rayleigh, mie, _ = self.densities(h_t)
        nu = d @ sun
        s_r = rayleigh[..., None] * self.beta_r  # scattering coefficients
        s_m = (mie * self.beta_m)[..., None]
        phase = (
            s_r * rayleigh_phase(nu)[:, None, None] + s_m * mie_phase(nu, m.mie_g)[:, None, None]
        )
        source = phase * self.sun_transmittance(h_t, mu_s)
        if with_multiple and m.has("multiple"):
            directions_at = np.broadcast_to(d[:, None, :], points.shape)
            source = source + self.multiple_source(points, directions_at, sun, h_t)
        light = np.einsum("pvc,pvc,pv->pc", through, source, dt)
        end = np.exp(-step_depth.sum(axis=1))
        if lit_ground and m.ground_albedo > 0.0 and ground.any():
            ground_point = start[ground] + t_max[ground, None] * d[ground]
            up = ground_point / np.linalg.norm(ground_point, axis=1, keepdims=True)
            mu_g = np.clip(up @ sun, -1.0, 1.0)
            lit = self.sun_transmittance(np.zeros(len(mu_g)), mu_g) * np.maximum(mu_g, 0.0)[:, None]
            lit = lit + self.ground_irradiance(mu_g, with_multiple)
            light[ground] += end[ground] * lit * m.ground_albedo / np.pi
        return light, end

    # -- the ground, lit by the sky --------------------------------------------------------------

    def ground_irradiance(self, mu_s, with_multiple: bool = True):
        """The sky's irradiance (N, 3) on the ground (altitude 0), per unit sun
        irradiance, with the sun at each cosine ``mu_s`` (N,) there: integrated at the
        grid's sun cosines (GROUND_NODE_SPACING) by ``ground_integral`` and interpolated
        between the four nearest (Lagrange, cubic)."""
        mu_s = np.clip(np.asarray(mu_s, float), -1.0, 1.0)
        x = (mu_s + 1.0) / GROUND_NODE_SPACING
        last = round(2.0 / GROUND_NODE_SPACING)
        first = np.clip(np.floor(x).astype(np.int64) - 1, 0, last - 3)
        nodes = self._ground_nodes(np.unique(first[:, None] + np.arange(4)), with_multiple)
        out = np.zeros((len(mu_s), 3))
        for k in range(4):
            weight = 1.0
            for j in range(4):
                if j != k:
                    weight = weight * (x - (first + j)) / (k - j)
            out += weight[:, None] * np.array([nodes[i] for i in first + k])
        return out

    def _ground_nodes(self, indices, with_multiple: bool) -> dict:
        """The ground's irradiance at grid nodes ``indices``, each integrated once for
        this air and quadrature (kept across references of the same planet and air)."""
        m = self.model
        multiple = with_multiple and m.has("multiple")
        if multiple and self.multiple is None:
            self.solve_multiple()
        air = replace(m, sun_elevation=0.0, sun_azimuth=0.0, altitude=0.0)
        key = (air, self.ground_quadrature, multiple)
        solution = self.multiple if multiple else None
        if key not in _GROUND_NODES or _GROUND_NODES[key][0] is not solution:
            if len(_GROUND_NODES) >= 8:
                _GROUND_NODES.pop(next(iter(_GROUND_NODES)))
            _GROUND_NODES[key] = (solution, {})  # the orders' solution kept with its nodes
        known = _GROUND_NODES[key][1]
        wanted = [int(i) for i in indices if int(i) not in known]
        if wanted:
            mu = np.array(wanted, float) * GROUND_NODE_SPACING - 1.0
            for i, e in zip(wanted, self.ground_integral(mu, with_multiple)):
                known[i] = e
        return known

    def ground_integral(self, mu_s, with_multiple: bool = True):
        """The sky's irradiance (N, 3) on the ground per unit sun irradiance for the sun
        at each cosine ``mu_s`` (N,): 2 x the integral over mu in (0, 1) and the azimuth
        phi from the sun in [0, pi] of L(mu, phi) mu (the sky is symmetric about the
        sun's vertical plane), L this reference's radiance seen from the ground, on
        Gauss-Legendre nodes in mu by midpoints in phi (``ground_quadrature``)."""
        rows, azimuths, view_steps, sun_steps = self.ground_quadrature
        below = replace(self.model, altitude=0.0)
        eye = AtmosphereReference(below, view_steps, sun_steps, self.ground_quadrature)
        if with_multiple and below.has("multiple"):
            eye.adopt_multiple(self)
        nodes, weights = np.polynomial.legendre.leggauss(rows)
        mu, w_mu = 0.5 * (nodes + 1.0), 0.5 * weights  # on (0, 1)
        phi = (np.arange(azimuths) + 0.5) * np.pi / azimuths
        mm, pp = np.meshgrid(mu, phi, indexing="ij")
        side = np.sqrt(1.0 - mm * mm)
        directions = np.stack([side * np.cos(pp), mm, side * np.sin(pp)], -1).reshape(-1, 3)
        weight = 2.0 * w_mu[:, None] * mu[:, None] * np.full(azimuths, np.pi / azimuths)
        out = []
        for c in np.atleast_1d(np.asarray(mu_s, float)):
            sun = np.array([np.sqrt(max(1.0 - c * c, 0.0)), c, 0.0])
            light, _ = eye._sky(directions, sun, with_multiple, lit_ground=False)
            out.append(weight.reshape(-1) @ light)
        return np.array(out).reshape(-1, 3)

    # -- multiple scattering by orders, on a grid ----------------------------------------------

    def solve_multiple(self, orders: int = 4, grid=(12, 24, 24, 12), ray_steps: int = 48):
        """Solve the orders 2 .. orders + 1 of the radiance field on a grid of (altitude,
        sun cosine, view cosine, azimuth from the sun), the ground reflecting each order
        into the next at ``ground_albedo``; kept for ``multiple_source``."""
        n_h, n_s, n_mu, n_phi = grid
        H = self.H
        self.grid_h = H * (np.arange(n_h) / (n_h - 1)) ** 2
        self.grid_s = np.linspace(-1.0, 1.0, n_s)
        self.grid_mu = -1.0 + (np.arange(n_mu) + 0.5) * 2.0 / n_mu
        self.grid_phi = (np.arange(n_phi) + 0.5) * np.pi / n_phi
        hh, ss, mm, pp = np.meshgrid(
            self.grid_h, self.grid_s, self.grid_mu, self.grid_phi, indexing="ij"
        )
        sin_m, sin_s = np.sqrt(1 - mm * mm), np.sqrt(1 - ss * ss)
        w = np.stack([sin_m * np.cos(pp), mm, sin_m * np.sin(pp)], axis=-1)  # local frame
        sun = np.stack([sin_s, ss, np.zeros_like(ss)], axis=-1)
        origin = np.zeros_like(w)
        origin[..., 1] = self.R + hh
        # The rays of the grid, marched in ray_steps midpoint steps on t = d u^2.
        ground = self.hits_ground(hh, mm)
        t_max = np.where(ground, self.distance_to_ground(hh, mm), self.distance_to_top(hh, mm))
        u = (np.arange(ray_steps) + 0.5) / ray_steps
        t = t_max[..., None] * u * u
        dt = t_max[..., None] * 2.0 * u / ray_steps
        h_t = self.altitude(hh[..., None], mm[..., None], t)
        points = origin[..., None, :] + t[..., None] * w[..., None, :]
        sigma = self.extinction(h_t)
        depth = sigma * dt[..., None]
        through = np.exp(-(np.cumsum(depth, axis=-2) - 0.5 * depth))
        rayleigh, mie, _ = self.densities(h_t)
        s_r = rayleigh[..., None] * self.beta_r
        s_m = (mie * self.beta_m)[..., None]
        sun_b = np.broadcast_to(sun[..., None, :], points.shape)
        w_b = np.broadcast_to(w[..., None, :], points.shape)
        up = points / (self.R + h_t)[..., None]
        mu_s_t = np.clip(np.einsum("...c,...c->...", up, sun_b), -1, 1)
        nu = np.einsum("...c,...c->...", w, sun)[..., None]
        first = (
            s_r * rayleigh_phase(nu)[..., None] + s_m * mie_phase(nu, self.model.mie_g)[..., None]
        ) * self.sun_transmittance(h_t, mu_s_t)
        radiance = np.einsum("...vc,...vc,...v->...c", through, first, dt)  # order 1
        albedo = float(self.model.ground_albedo)
        if albedo > 0.0:
            # The grid's rays that meet the ground see it lit by the sun in order 1, and
            # by each order's light falling on it in the next.
            end = np.exp(-depth.sum(axis=-2))
            ground_point = origin + t_max[..., None] * w
            up_g = ground_point / np.linalg.norm(ground_point, axis=-1, keepdims=True)
            mu_g = np.clip(np.einsum("...c,...c->...", up_g, sun), -1, 1)
            seen = np.where(ground[..., None], end * albedo / np.pi, 0.0)
            sunlit = self.sun_transmittance(np.zeros_like(mu_g), mu_g)
            radiance += seen * sunlit * np.maximum(mu_g, 0.0)[..., None]
        phase_r, phase_m = self._phase_matrices()
        scat_r = self.beta_r * np.exp(-self.grid_h / self.model.rayleigh_scale_height)[:, None]
        scat_m = self.beta_m * np.exp(-self.grid_h / self.model.mie_scale_height)
        total = np.zeros_like(radiance)
        coords = self._grid_coordinates(points, w_b, sun_b, h_t)
        for _ in range(orders):
            if albedo > 0.0:
                falling = self._grid_ground_irradiance(radiance)  # (n_s, 3)
            flat = radiance.reshape(n_h, n_s, n_mu * n_phi, 3)
            source = np.einsum("de,hsec->hsdc", phase_r, flat) * scat_r[:, None, None, :]
            source += np.einsum("de,hsec->hsdc", phase_m, flat) * scat_m[:, None, None, None]
            source = source.reshape(radiance.shape)
            total += source
            radiance = np.einsum(
                "...vc,...vc,...v->...c", through, self._interpolate(source, coords), dt
            )
            if albedo > 0.0:
                reflected = [np.interp(mu_g, self.grid_s, falling[:, c]) for c in range(3)]
                radiance += seen * np.stack(reflected, axis=-1)
        self.multiple = total  # the source of orders 2 .. orders + 1, per metre

    def _grid_ground_irradiance(self, radiance):
        """The irradiance (n_s, 3) on the ground of a radiance field on the grid: its
        rays at altitude 0 going up, times their cosine and their cells' solid angle
        (the azimuth's half doubled)."""
        n_mu, n_phi = len(self.grid_mu), len(self.grid_phi)
        up = self.grid_mu > 0.0
        weight = self.grid_mu[up] * (2.0 / n_mu) * (2.0 * np.pi / n_phi)
        return np.einsum("smpc,m->sc", radiance[0][:, up], weight)

    def adopt_multiple(self, other: AtmosphereReference) -> None:
        """Take ``other``'s solution of the orders (the same planet and air: the field
        does not depend on where the sun is, which is its own axis)."""
        if other.multiple is None:
            other.solve_multiple()
        self.multiple = other.multiple
        self.grid_h, self.grid_s = other.grid_h, other.grid_s
        self.grid_mu, self.grid_phi = other.grid_mu, other.grid_phi

    def _phase_matrices(self):
        """The quadrature of the phase functions over the grid's directions: row d gives
        each direction e's weight, folded over the azimuth's symmetry, normalised to 1."""
        mu, phi = np.meshgrid(self.grid_mu, self.grid_phi, indexing="ij")
        mu, phi = mu.ravel(), phi.ravel()
        sin = np.sqrt(1 - mu * mu)
        matrices = []
        for phase in (rayleigh_phase, lambda c: mie_phase(c, self.model.mie_g)):
            weights = 0.0
            for sign in (1.0, -1.0):  # phi' and -phi': the field is symmetric in azimuth
                cos = mu[:, None] * mu[None, :] + sin[:, None] * sin[None, :] * np.cos(
                    phi[:, None] - sign * phi[None, :]
                )
                weights = weights + phase(np.clip(cos, -1, 1))
            matrices.append(weights / weights.sum(axis=1, keepdims=True))
        return matrices

    def _grid_coordinates(self, points, w, sun, h):
        """Fractional grid indices (..., 4) of points and directions in the field."""
        up = points / (self.R + h)[..., None]
        mu = np.clip(np.einsum("...c,...c->...", up, w), -1, 1)
        mu_s = np.clip(np.einsum("...c,...c->...", up, sun), -1, 1)
        cos_phi = (np.einsum("...c,...c->...", w, sun) - mu * mu_s) / np.maximum(
            np.sqrt((1 - mu * mu) * (1 - mu_s * mu_s)), 1e-12
        )
        phi = np.arccos(np.clip(cos_phi, -1, 1))
        n_h, n_s, n_mu, n_phi = (
            len(self.grid_h),
            len(self.grid_s),
            len(self.grid_mu),
            len(self.grid_phi),
        )
        return np.stack(
            [
                np.sqrt(np.clip(h / self.H, 0, 1)) * (n_h - 1),
                (mu_s + 1) / 2 * (n_s - 1),
                (mu + 1) / 2 * n_mu - 0.5,
                phi / np.pi * n_phi - 0.5,
            ],
            axis=-1,
        )

    def _interpolate(self, field, coords):
        """Multilinear interpolation of ``field`` (grid..., 3) at fractional indices,
        in batches of points so that the sixteen corners' arrays stay small."""
        flat = coords.reshape(-1, 4)
        out = np.empty((len(flat), 3))
        for start in range(0, len(flat), 1 << 20):
            out[start : start + (1 << 20)] = self._interpolate_batch(
                field, flat[start : start + (1 << 20)]
            )
        return out.reshape(*coords.shape[:-1], 3)

    def _interpolate_batch(self, field, coords):
        shape = field.shape[:4]
        base, frac = [], []
        for axis in range(4):
            x = np.clip(coords[..., axis], 0, shape[axis] - 1)
            i = np.minimum(np.floor(x).astype(np.int64), shape[axis] - 2)
            base.append(i)
            frac.append(x - i)
        out = 0.0
        for corner in range(16):
            weight = 1.0
            index = []
            for axis in range(4):
                bit = (corner >> axis) & 1
                index.append(base[axis] + bit)
                weight = weight * (frac[axis] if bit else 1 - frac[axis])
            out = out + field[tuple(index)] * weight[..., None]
        return out

    def multiple_source(self, points, directions, sun, h):
        """The light of orders 2 and up scattered towards the eye, per metre, at points."""
        if self.multiple is None:
            self.solve_multiple()
        # The grid's frame puts the sun in the x-y plane of each point: only cosines and
        # the azimuth between the view and the sun enter, so any frame serves.
        sun_b = np.broadcast_to(sun, points.shape)
        coords = self._grid_coordinates(points, directions, sun_b, h)
        return self._interpolate(self.multiple, coords)
