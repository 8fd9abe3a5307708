//! `--mujoco-integrator` and `--mujoco-compiler`: how MuJoCo (feature
//! `mujoco`) reads the arm (every command that builds it: `dynamics`, `lqr`,
//! `simulate`, `crosscheck`, `diff`) and steps it (`simulate --plant mujoco`,
//! the crosscheck's closed loop).

use clap::Args;

use armcheck::registry::ModelBuilder;

/// How MuJoCo reads the URDF, on the command line.
#[derive(Args, Debug, Clone)]
pub struct MujocoCompiler {
    /// A <compiler> attribute for MuJoCo's URDF import, repeatable, e.g. fusestatic=false (feature `mujoco`).
    #[arg(long = "mujoco-compiler", value_name = "KEY=VALUE", value_parser = parse_setting)]
    pub mujoco_compiler: Vec<(String, String)>,
}

/// MuJoCo's settings on the command line: how it reads and how it steps the arm.
#[derive(Args, Debug, Clone)]
pub struct MujocoArgs {
    /// MuJoCo plant integrator: euler, rk4 or implicitfast (feature `mujoco`).
    #[arg(long, default_value = "euler")]
    pub mujoco_integrator: String,
    #[command(flatten)]
    pub compiler: MujocoCompiler,
}

fn parse_setting(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not KEY=VALUE"))?;
    Ok((k.trim().to_string(), v.trim().to_string()))
}

/// The error of a MuJoCo flag in a build without MuJoCo.
#[cfg(not(feature = "mujoco"))]
const WITHOUT: &str = "this armcheck was built without MuJoCo: build with `--features mujoco` (needs `pip install mujoco`)";

#[cfg(feature = "mujoco")]
impl MujocoCompiler {
    /// The registry's models, `mujoco` read with these settings.
    pub fn models(&self) -> Result<Vec<ModelBuilder>, String> {
        Ok(armcheck::registry::with_mujoco(&self.options(
            armcheck::engine::mujoco::MujocoIntegrator::Euler,
        )))
    }

    /// MuJoCo's options with these settings and `integrator`.
    pub fn options(
        &self,
        integrator: armcheck::engine::mujoco::MujocoIntegrator,
    ) -> armcheck::engine::mujoco::MujocoOptions {
        armcheck::engine::mujoco::MujocoOptions {
            compiler: self.mujoco_compiler.clone(),
            integrator,
            ..Default::default()
        }
    }
}

#[cfg(not(feature = "mujoco"))]
impl MujocoCompiler {
    /// The registry's models; a MuJoCo setting is an error without MuJoCo.
    pub fn models(&self) -> Result<Vec<ModelBuilder>, String> {
        if self.mujoco_compiler.is_empty() {
            Ok(armcheck::registry::ALL.to_vec())
        } else {
            Err(WITHOUT.into())
        }
    }
}

#[cfg(feature = "mujoco")]
impl MujocoArgs {
    /// The plant kind and MuJoCo options these flags ask for.
    pub fn plant(
        &self,
    ) -> Result<
        (
            armcheck::scenario::PlantKind,
            armcheck::engine::mujoco::MujocoOptions,
        ),
        String,
    > {
        use armcheck::engine::mujoco::MujocoIntegrator;
        let integrator = MujocoIntegrator::parse(&self.mujoco_integrator).ok_or_else(|| {
            format!(
                "--mujoco-integrator is euler, rk4 or implicitfast, not '{}'",
                self.mujoco_integrator
            )
        })?;
        Ok((
            armcheck::scenario::PlantKind::Mujoco(integrator),
            self.compiler.options(integrator),
        ))
    }
}

#[cfg(not(feature = "mujoco"))]
impl MujocoArgs {
    /// Without the feature there is no MuJoCo plant.
    pub fn plant(&self) -> Result<std::convert::Infallible, String> {
        Err(WITHOUT.into())
    }
}
