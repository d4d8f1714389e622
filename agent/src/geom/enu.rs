//! A local east-north-up frame tangent to the WGS84 ellipsoid at an origin, and the exact
//! conversions to and from latitude/longitude (through Earth-centred coordinates, so a 2 km
//! map has no projection error to speak of).

const A: f64 = 6_378_137.0;
const F: f64 = 1.0 / 298.257_223_563;
const E2: f64 = F * (2.0 - F);

/// East-north-up metres around `origin` (`[lat, lon]` degrees, altitude 0).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnuFrame {
    pub origin_lat_lon: [f64; 2],
    origin_ecef: [f64; 3],
}

fn ecef(lat_deg: f64, lon_deg: f64, alt_m: f64) -> [f64; 3] {
    let (lat, lon) = (lat_deg.to_radians(), lon_deg.to_radians());
    let n = A / (1.0 - E2 * lat.sin().powi(2)).sqrt();
    [
        (n + alt_m) * lat.cos() * lon.cos(),
        (n + alt_m) * lat.cos() * lon.sin(),
        (n * (1.0 - E2) + alt_m) * lat.sin(),
    ]
}

impl EnuFrame {
    pub fn new(origin_lat_lon: [f64; 2]) -> Self {
        EnuFrame {
            origin_lat_lon,
            origin_ecef: ecef(origin_lat_lon[0], origin_lat_lon[1], 0.0),
        }
    }

    fn sin_cos(&self) -> (f64, f64, f64, f64) {
        let (lat, lon) = (
            self.origin_lat_lon[0].to_radians(),
            self.origin_lat_lon[1].to_radians(),
        );
        (lat.sin(), lat.cos(), lon.sin(), lon.cos())
    }

    /// `[east, north, up]` metres of a `[lat, lon]` point at altitude `alt_m`.
    pub fn to_enu(&self, lat_lon: [f64; 2], alt_m: f64) -> [f64; 3] {
        let p = ecef(lat_lon[0], lat_lon[1], alt_m);
        let d = [
            p[0] - self.origin_ecef[0],
            p[1] - self.origin_ecef[1],
            p[2] - self.origin_ecef[2],
        ];
        let (sl, cl, so, co) = self.sin_cos();
        [
            -so * d[0] + co * d[1],
            -sl * co * d[0] - sl * so * d[1] + cl * d[2],
            cl * co * d[0] + cl * so * d[1] + sl * d[2],
        ]
    }

    /// `[east, north]` of a `[lat, lon]` point on the ground.
    pub fn to_en(&self, lat_lon: [f64; 2]) -> [f64; 2] {
        let p = self.to_enu(lat_lon, 0.0);
        [p[0], p[1]]
    }

    /// `[lat, lon, alt]` of an `[east, north, up]` point.
    pub fn to_wgs84(&self, enu: [f64; 3]) -> [f64; 3] {
        let (sl, cl, so, co) = self.sin_cos();
        let [e, n, u] = enu;
        let x = self.origin_ecef[0] - so * e - sl * co * n + cl * co * u;
        let y = self.origin_ecef[1] + co * e - sl * so * n + cl * so * u;
        let z = self.origin_ecef[2] + cl * n + sl * u;
        let lon = y.atan2(x);
        let p = (x * x + y * y).sqrt();
        // Fixed-point iteration on latitude; converges to sub-millimetre in a few steps.
        let mut lat = z.atan2(p * (1.0 - E2));
        let mut alt = 0.0;
        for _ in 0..6 {
            let nn = A / (1.0 - E2 * lat.sin().powi(2)).sqrt();
            alt = p / lat.cos() - nn;
            lat = z.atan2(p * (1.0 - E2 * nn / (nn + alt)));
        }
        [lat.to_degrees(), lon.to_degrees(), alt]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact_to_a_millimetre() {
        let frame = EnuFrame::new([40.7484, -73.9857]);
        for enu in [
            [0.0, 0.0, 0.0],
            [1000.0, -700.0, 30.0],
            [-2000.0, 2000.0, 120.0],
        ] {
            let geo = frame.to_wgs84(enu);
            let back = frame.to_enu([geo[0], geo[1]], geo[2]);
            for k in 0..3 {
                assert!(
                    (back[k] - enu[k]).abs() < 1e-3,
                    "{enu:?} -> {geo:?} -> {back:?}"
                );
            }
        }
    }

    #[test]
    fn one_millidegree_north_is_about_111_m() {
        let frame = EnuFrame::new([41.8268, -71.4025]);
        let p = frame.to_en([41.8278, -71.4025]);
        assert!(p[0].abs() < 1e-6 && (p[1] - 111.07).abs() < 0.1, "{p:?}");
    }
}
