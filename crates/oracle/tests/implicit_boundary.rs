//! `ImplicitSurface::inside_on_boundary`: an expression whose inside reaches
//! the bounding box is not a closed surface inside it.

use glam::DVec3;
use oracle::{Aabb, ImplicitSurface};

fn bbox() -> Aabb {
    Aabb::new(DVec3::splat(-1.5), DVec3::splat(1.5))
}

#[test]
fn an_infinite_cylinder_reaches_the_box_and_a_ball_does_not() {
    let cylinder = ImplicitSurface::from_expression("x^2 + y^2 - 1", bbox()).unwrap();
    let p = cylinder
        .inside_on_boundary(16)
        .expect("the cylinder leaves the box");
    assert!(cylinder.value(p) < 0.0);
    assert!((p.z.abs() - 1.5).abs() < 1e-12, "found on a cap face: {p}");
    let ball = ImplicitSurface::from_expression("x^2 + y^2 + z^2 - 1", bbox()).unwrap();
    assert_eq!(ball.inside_on_boundary(64), None);
}
