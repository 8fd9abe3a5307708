//! `diff --engine`: what MuJoCo and rapier3d-urdf make of the shipped URDFs.

mod common;

#[cfg(any(feature = "mujoco", feature = "rapier3d-urdf"))]
mod engines {
    use armcheck::diff::{self, Cause, Described, DiffReport, NameMap, Reading, States};
    use armcheck::model::UrdfDocument;
    use armcheck::{ArmModel, LoadOptions};

    fn run(name: &str, tol: f64, read: impl Fn(&str, &ArmModel, &States) -> Reading) -> DiffReport {
        let path = format!("{}/urdf/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        run_text(&text, name, tol, read)
    }

    fn run_text(
        text: &str,
        name: &str,
        tol: f64,
        read: impl Fn(&str, &ArmModel, &States) -> Reading,
    ) -> DiffReport {
        let model = ArmModel::from_urdf_str(text, name, &LoadOptions::default()).unwrap();
        let states = States::sample(&model, 6, 14);
        let b = read(text, &model, &states);
        let options = LoadOptions::default();
        let urdf = UrdfDocument::parse(text, name).unwrap().robot().unwrap();
        let a = Described {
            urdf: &urdf,
            model: &model,
            options: &options,
        };
        diff::diff(&a, &b, &states, &NameMap::default(), tol).unwrap()
    }

    fn cause_of(r: &DiffReport, body: &str, quantity: &str) -> Option<Cause> {
        r.divergences
            .iter()
            .find(|d| d.body == body && d.quantity == quantity)
            .map(|d| d.cause)
    }

    #[cfg(feature = "mujoco")]
    #[test]
    fn mujoco_reads_every_shipped_arm_as_armcheck_does() {
        crate::common::in_scratch_dir();
        use armcheck::engine::mujoco::MujocoOptions;
        for name in [
            "spherical_arm.urdf",
            "planar_2link.urdf",
            "puma560.urdf",
            "ur5.urdf",
            "test_rotated_inertials.urdf",
        ] {
            for fuse in ["true", "false"] {
                let options = MujocoOptions {
                    compiler: vec![("fusestatic".into(), fuse.into())],
                    ..MujocoOptions::default()
                };
                // Both readers are f64: 1e-9 leaves room for rounding only.
                let r = run(name, 1e-9, |t, m, s| {
                    let urdf = UrdfDocument::parse(t, "a.urdf").unwrap().robot().unwrap();
                    diff::mujoco::read_mujoco(&urdf, m, &options, s).unwrap()
                });
                assert!(
                    r.agree,
                    "{name} fusestatic={fuse}: {:?} {:?}",
                    r.first_divergence, r.terms
                );
            }
        }
    }

    /// One joint about gravity's axis: G and b are zero by symmetry, and
    /// their rounding differs between the readers (b 1e-17 N·m apart).
    #[cfg(feature = "mujoco")]
    #[test]
    fn terms_zero_by_symmetry_agree_with_mujoco() {
        crate::common::in_scratch_dir();
        let text = r#"<robot name="one"><link name="base"/>
  <link name="l1"><inertial><origin xyz="0.3 0.1 0"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
</robot>"#;
        let options = armcheck::engine::mujoco::MujocoOptions::default();
        let read = |t: &str, m: &ArmModel, s: &States| {
            let urdf = UrdfDocument::parse(t, "one.urdf").unwrap().robot().unwrap();
            diff::mujoco::read_mujoco(&urdf, m, &options, s).unwrap()
        };
        let r = run_text(text, "one.urdf", diff::DEFAULT_TOL, read);
        // Against M's torque at a unit acceleration (1e-6 of 0.24 N·m) the
        // rounding reads 1.4e-11 on these 6 states (5.8e-11 on the CLI's
        // 20), asserted 1e-9; against the absolute floor of 1e-12 it read
        // 1.4e-5, past the default tolerance of 1e-6.
        assert!(r.agree, "{:?} {:?}", r.first_divergence, r.terms);
        assert!(r.terms.b.max_rel < 1e-9, "{:?}", r.terms);
    }

    #[cfg(feature = "mujoco")]
    #[test]
    fn a_mujoco_compiler_setting_reaches_mujoco_and_the_diff_names_it() {
        crate::common::in_scratch_dir();
        use armcheck::engine::mujoco::MujocoOptions;
        // boundmass="5": MuJoCo raises every lighter body to 5 kg. The UR5's
        // shoulder_link (3.7 kg) is the first body, so the first divergence.
        let options = MujocoOptions {
            compiler: vec![("boundmass".into(), "5".into())],
            ..MujocoOptions::default()
        };
        let r = run("ur5.urdf", 1e-9, |t, m, s| {
            let urdf = UrdfDocument::parse(t, "a.urdf").unwrap().robot().unwrap();
            diff::mujoco::read_mujoco(&urdf, m, &options, s).unwrap()
        });
        let d = r.first_divergence.as_ref().unwrap();
        assert_eq!(
            (d.body.as_str(), d.quantity, d.cause),
            ("shoulder_link", "mass", Cause::Unknown)
        );
        assert_eq!(d.b, serde_json::json!(5.0));
        // upper_arm_link (8.393 kg) is left alone.
        assert_eq!(cause_of(&r, "upper_arm_link", "mass"), None);
    }

    #[cfg(feature = "rapier3d-urdf")]
    #[test]
    fn rapier3d_urdf_drops_inertial_rotations_and_dynamics() {
        let read = |t: &str, m: &ArmModel, s: &States| {
            diff::rapier3d_urdf::read_rapier3d_urdf(t, m, s).unwrap()
        };
        // f32: 1e-5 is 80 ε_f32 on unit-sized numbers; the behaviours below are 1e-2 or more.
        let ur5 = run("ur5.urdf", 1e-5, read);
        assert!(!ur5.agree);
        let first = ur5.first_divergence.as_ref().unwrap();
        // <dynamics> ignored: Rapier's default multibody damping 0.1 stays.
        assert_eq!(
            (first.body.as_str(), first.quantity, first.cause),
            ("shoulder_link", "damping", Cause::DampingDefault)
        );
        for body in [
            "upper_arm_link",
            "forearm_link",
            "wrist_1_link",
            "wrist_2_link",
        ] {
            assert_eq!(
                cause_of(&ur5, body, "inertia"),
                Some(Cause::InertialRotationDropped),
                "{body}"
            );
        }
        assert!(ur5.terms.m.max_rel > 0.1, "{}", ur5.terms.m.max_rel);
        // Gravity sees only the centres of mass, which the importer keeps.
        assert!(ur5.terms.g.max_rel < 1e-5, "{}", ur5.terms.g.max_rel);
        let puma = run("puma560.urdf", 1e-5, read);
        for body in ["link1", "link3", "link4", "link5"] {
            assert_eq!(
                cause_of(&puma, body, "inertia"),
                Some(Cause::InertialRotationDropped),
                "{body}"
            );
        }
        // The empty root squeezed out takes the pedestal mount's origin with
        // it: the base's offset, reported once as the base's, and the bodies
        // below compared in its frame show no pose of their own.
        let rotated = run("test_rotated_inertials.urdf", 1e-5, read);
        assert_eq!(
            cause_of(&rotated, "world_base", "pose"),
            Some(Cause::FixedJointMerge)
        );
        assert!(
            rotated
                .divergences
                .iter()
                .all(|d| d.body == "world_base" || !d.quantity.starts_with("pose")),
            "{:?}",
            rotated.divergences
        );
        // The paper's arm has no rotated inertials: only the damping differs.
        let spherical = run("spherical_arm.urdf", 1e-5, read);
        assert!(
            spherical
                .divergences
                .iter()
                .all(|d| d.quantity == "damping"),
            "{:?}",
            spherical.divergences
        );
    }
}
