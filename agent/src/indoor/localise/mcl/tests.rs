use super::*;

#[test]
fn a_config_file_names_an_unknown_field_and_fills_the_rest_from_the_defaults() {
    let config: MclConfig = ron::from_str("(particles: 500)").unwrap();
    assert_eq!(config.particles, 500);
    assert_eq!(config.ratio, MclConfig::default().ratio);
    let err = ron::from_str::<MclConfig>("(particle: 500)")
        .unwrap_err()
        .to_string();
    assert!(err.contains("particle"), "{err}");
}

#[test]
fn pidrone_is_30_particles_200_features_and_5_cm() {
    let c = MclConfig::pidrone();
    assert_eq!(
        (c.particles, c.features_per_frame, c.min_matches),
        (30, 200, 10)
    );
    assert_eq!((c.ratio, c.sigma_xy_m, c.sigma_yaw_rad), (0.7, 0.05, 0.01));
    assert_eq!(c.bad_updates_before_reinit, 10);
}
