//! `--mujoco-integrator` and `--mujoco-compiler`: how MuJoCo (feature
//! `mujoco`) reads and steps the arm for `simulate --plant mujoco`.

use clap::Args;

/// MuJoCo's settings on the command line.
#[derive(Args, Debug, Clone)]
pub struct MujocoArgs {
    /// MuJoCo plant integrator: euler, rk4 or implicitfast (feature `mujoco`).
    #[arg(long, default_value = "euler")]
    pub mujoco_integrator: String,
    /// A <compiler> attribute for MuJoCo's URDF import, repeatable, e.g. fusestatic=false.
    #[arg(long = "mujoco-compiler", value_name = "KEY=VALUE", value_parser = parse_setting)]
    pub mujoco_compiler: Vec<(String, String)>,
}

fn parse_setting(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not KEY=VALUE"))?;
    Ok((k.trim().to_string(), v.trim().to_string()))
}

#[cfg(feature = "mujoco")]
impl MujocoArgs {
    /// The plant kind and MuJoCo options these flags ask for.
    pub fn plant(
        &self,
        locks: &[(String, f64)],
    ) -> Result<
        (
            armcheck::scenario::PlantKind,
            armcheck::engine::mujoco::MujocoOptions,
        ),
        String,
    > {
        use armcheck::engine::mujoco::{MujocoIntegrator, MujocoOptions};
        let integrator = MujocoIntegrator::parse(&self.mujoco_integrator).ok_or_else(|| {
            format!(
                "--mujoco-integrator is euler, rk4 or implicitfast, not '{}'",
                self.mujoco_integrator
            )
        })?;
        let options = MujocoOptions {
            compiler: self.mujoco_compiler.clone(),
            integrator,
            locks: locks.to_vec(),
        };
        Ok((armcheck::scenario::PlantKind::Mujoco(integrator), options))
    }
}

#[cfg(not(feature = "mujoco"))]
impl MujocoArgs {
    /// Without the feature there is no MuJoCo plant.
    pub fn plant(&self, _locks: &[(String, f64)]) -> Result<std::convert::Infallible, String> {
        Err("this armcheck was built without MuJoCo: build with `--features mujoco` (needs `pip install mujoco`)".into())
    }
}
