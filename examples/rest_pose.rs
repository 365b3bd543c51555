//! Prints the true rest pose of the chapter 7–8 arm at nominal pressures.
//!
//! `cargo run --example rest_pose`
use pmctl::model::nalgebra::Vector2;
use pmctl::model::Arm2;

fn main() {
    let guess = Vector2::new(-core::f64::consts::FRAC_PI_4, core::f64::consts::FRAC_PI_2);
    for (name, arm) in [("nominal", Arm2::<f64>::nominal()), ("table3", Arm2::<f64>::table3())] {
        match arm.rest_pose(guess) {
            Ok(r) => println!(
                "{name:<8} rests at θ = ({:.4}, {:.4}) rad = ({:.2}°, {:.2}°), on stop {:?}, residual torque ({:.3}, {:.3}) N·m; the text says (−45°, 90°)",
                r.position[0],
                r.position[1],
                r.position[0].to_degrees(),
                r.position[1].to_degrees(),
                r.on_stop,
                r.residual_torque[0],
                r.residual_torque[1]
            ),
            Err(e) => println!("{name:<8} no rest pose found: {e}"),
        }
        match arm.equilibrium(guess) {
            Some(q) => println!(
                "{name:<8} interior equilibrium (unstable if the arm did not settle there): ({:.4}, {:.4}) rad = ({:.2}°, {:.2}°)",
                q[0], q[1], q[0].to_degrees(), q[1].to_degrees()
            ),
            None => println!("{name:<8} no interior equilibrium near (−45°, 90°)"),
        }
    }
}
