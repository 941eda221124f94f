//! URDF front-end: one malformed file per defect of docs/conventions.md ("URDF input"), each
//! rejected with an error naming the file and the link or joint; merging of fixed joints checked
//! against hand-computed inertias; order independence; RotorS motor-model blocks.

use aerovdc_model::{parse_model, Model, UrdfError, UrdfErrorKind};
use aerovdc_model::{rotation_zyx, JointKind, SpinDirection};
use nalgebra::{Matrix3, Vector3};

/// A valid quadrotor with a 2-link arm, a battery fixed to the base (offset and rotated), an
/// inertial `origin rpy` on link 2 and a fixed end-effector link.
const TEMPLATE: &str = r#"<?xml version="1.0"?>
<robot name="template_quad">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <link name="battery">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="battery_mount" type="fixed">
    <origin xyz="0.02 0 -0.05" rpy="0 0 0.5"/>
    <parent link="base_link"/>
    <child link="battery"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0 0 -0.08" rpy="0 1.5707963267948966 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0.3 0.2 0.1"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="3"/>
  </joint>
  <link name="ee"/>
  <joint name="ee_fixed" type="fixed">
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="ee"/>
  </joint>
  ROTORS
  <aerovdc>
    <end_effector link="ee"/>
    <rotor joint="rotor_0_joint" kT="1e-5" kQ="1.6e-7" direction="ccw" max_speed="1000"/>
    <rotor joint="rotor_1_joint" kT="1e-5" kQ="1.6e-7" direction="cw"/>
    <rotor joint="rotor_2_joint" kT="1e-5" kQ="1.6e-7" direction="ccw"/>
    <rotor joint="rotor_3_joint" kT="1e-5" kQ="1.6e-7" direction="cw"/>
  </aerovdc>
</robot>
"#;

fn rotors_xml() -> String {
    (0..4)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_4 + i as f64 * std::f64::consts::FRAC_PI_2;
            format!(
                r#"<link name="rotor_{i}">
    <inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/></inertial>
  </link>
  <joint name="rotor_{i}_joint" type="continuous">
    <origin xyz="{x} {y} 0.03" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="rotor_{i}"/>
    <axis xyz="0 0 1"/>
  </joint>
  "#,
                x = 0.25 * a.cos(),
                y = 0.25 * a.sin()
            )
        })
        .collect()
}

fn template() -> String {
    TEMPLATE.replace("ROTORS", &rotors_xml())
}

fn parse(text: &str) -> Result<Model, UrdfError> {
    parse_model(text, "robots/test_case.urdf")
}

/// Parses `text`, expects an error, and checks that its message names the file and `names`.
fn rejects(text: &str, names: &[&str]) -> UrdfErrorKind {
    let err = parse(text).expect_err("the malformed file was accepted");
    let msg = err.to_string();
    assert!(
        msg.starts_with("robots/test_case.urdf: "),
        "no file in: {msg}"
    );
    for n in names {
        assert!(msg.contains(n), "'{n}' missing from: {msg}");
    }
    err.kind
}

fn edit(from: &str, to: &str) -> String {
    let t = template();
    assert!(t.contains(from), "template has no '{from}'");
    t.replacen(from, to, 1)
}

#[test]
fn template_is_valid_and_has_the_thesis_roles() {
    let m = parse(&template()).unwrap();
    assert_eq!(m.name, "template_quad");
    assert_eq!(m.base.link, "base_link");
    assert_eq!(m.base.merged_links, vec!["battery".to_string()]);
    assert_eq!(m.n_arm(), 2);
    assert_eq!(m.n_rotors(), 4);
    assert_eq!(m.n_dof(), 12);
    assert_eq!(m.n_bodies(), 8);
    assert_eq!(m.end_effector.link, "ee");
    assert_eq!(m.end_effector.object.mass, 0.0);
    assert!((m.end_effector.pose.translation - Vector3::new(0.2, 0.0, 0.0)).norm() < 1e-15);
    assert_eq!(m.rotors[0].direction, SpinDirection::Ccw);
    assert_eq!(m.rotors[1].direction, SpinDirection::Cw);
    assert_eq!(m.rotors[0].max_speed, Some(1000.0));
    assert_eq!(m.arm[0].joint.limits, Some((-2.0, 2.0)));
    assert_eq!(m.arm[0].joint.effort_limit, Some(10.0));
    assert!((m.total_mass() - 2.54).abs() < 1e-12);
    assert_eq!(m.allocation_rank(), 4);
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(
        names,
        [
            "joint1",
            "joint2",
            "rotor_0_joint",
            "rotor_1_joint",
            "rotor_2_joint",
            "rotor_3_joint"
        ]
    );
}

#[test]
fn fixed_joint_merge_shifts_and_rotates_inertia() {
    let m = parse(&template()).unwrap();
    // Hand computation: battery (0.5 kg, diag(1e-3, 2e-3, 2.5e-3) rotated by Rz(0.5)) at
    // (0.02, 0, −0.05) merged with the base (1.5 kg at the origin).
    let rb = rotation_zyx(0.0, 0.0, 0.5);
    let ib = rb * Matrix3::from_diagonal(&Vector3::new(1e-3, 2e-3, 2.5e-3)) * rb.transpose();
    let com = Vector3::new(0.02, 0.0, -0.05) * 0.5 / 2.0;
    let d_base = -com;
    let d_batt = Vector3::new(0.02, 0.0, -0.05) - com;
    let steiner =
        |m: f64, d: Vector3<f64>| m * (Matrix3::identity() * d.dot(&d) - d * d.transpose());
    let expected = Matrix3::from_diagonal(&Vector3::new(0.03, 0.03, 0.05))
        + steiner(1.5, d_base)
        + ib
        + steiner(0.5, d_batt);
    let base = &m.base.inertia;
    assert!((base.mass - 2.0).abs() < 1e-15);
    assert!((base.com - com).norm() < 1e-15);
    assert!(
        (base.inertia_com - expected).norm() < 1e-15,
        "{}",
        base.inertia_com - expected
    );
}

#[test]
fn inertial_origin_rpy_rotates_the_inertia() {
    let m = parse(&template()).unwrap();
    let r = rotation_zyx(0.3, 0.2, 0.1);
    let expected = r * Matrix3::from_diagonal(&Vector3::new(1e-4, 8e-4, 8e-4)) * r.transpose();
    let link2 = &m.arm[1].body.inertia;
    assert!((link2.inertia_com - expected).norm() < 1e-18);
    assert!((link2.com - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15);
    assert!(
        (link2.inertia_com[(0, 1)]).abs() > 1e-6,
        "off-diagonal terms must appear"
    );
}

#[test]
fn fixed_links_between_movable_joints_fold_into_the_joint_origin() {
    // link1 → (fixed) elbow_spacer → joint2: joint2's origin must include the spacer's pose.
    let text = edit(
        r#"<joint name="joint2" type="revolute">
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <parent link="link1"/>"#,
        r#"<joint name="joint2" type="revolute">
    <origin xyz="0.05 0 0" rpy="0 0 0.2"/>
    <parent link="elbow_spacer"/>"#,
    )
    .replace(
        "<link name=\"ee\"/>",
        r#"<link name="ee"/>
  <link name="elbow_spacer"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="spacer_fixed" type="fixed">
    <origin xyz="0.15 0 0" rpy="0.1 0 0"/>
    <parent link="link1"/>
    <child link="elbow_spacer"/>
  </joint>"#,
    );
    let m = parse(&text).unwrap();
    let o = &m.arm[1].joint.origin;
    let expected_r = rotation_zyx(0.1, 0.0, 0.0) * rotation_zyx(0.0, 0.0, 0.2);
    let expected_t =
        Vector3::new(0.15, 0.0, 0.0) + rotation_zyx(0.1, 0.0, 0.0) * Vector3::new(0.05, 0.0, 0.0);
    assert!((o.rotation - expected_r).norm() < 1e-15);
    assert!((o.translation - expected_t).norm() < 1e-15);
    assert_eq!(m.arm[0].body.merged_links, vec!["elbow_spacer".to_string()]);
    assert!((m.arm[0].body.inertia.mass - 0.35).abs() < 1e-15);
}

#[test]
fn links_and_joints_in_any_order_give_the_same_model() {
    let text = template();
    let body_start = text.find("<link name=\"base_link\">").unwrap();
    let body_end = text.find("<aerovdc>").unwrap();
    let body = &text[body_start..body_end];
    // Split into top-level elements and reverse them.
    let mut elements: Vec<String> = Vec::new();
    let mut rest = body.trim();
    while !rest.is_empty() {
        let tag = if rest.starts_with("<link") {
            "link"
        } else {
            "joint"
        };
        let self_closing = rest.find("/>").unwrap();
        let open_end = rest.find('>').unwrap();
        let end = if tag == "link" && self_closing + 1 == open_end {
            open_end + 1
        } else {
            rest.find(&format!("</{tag}>")).unwrap() + tag.len() + 3
        };
        elements.push(rest[..end].to_string());
        rest = rest[end..].trim();
    }
    elements.reverse();
    let shuffled = format!(
        "{}{}\n  {}",
        &text[..body_start],
        elements.join("\n  "),
        &text[body_end..]
    );
    let a = parse(&text).unwrap();
    let b = parse(&shuffled).unwrap();
    assert_eq!(a.base, b.base);
    assert_eq!(a.arm, b.arm);
    assert_eq!(a.rotors, b.rotors);
    assert_eq!(a.end_effector, b.end_effector);
}

#[test]
fn any_axis_is_normalised_and_prismatic_joints_work() {
    let text = edit(
        r#"<axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>"#,
        r#"<axis xyz="0 3 4"/>
    <limit lower="-0.1" upper="0.1" effort="10" velocity="3"/>"#,
    )
    .replacen(
        r#"<joint name="joint1" type="revolute">"#,
        r#"<joint name="joint1" type="prismatic">"#,
        1,
    );
    let m = parse(&text).unwrap();
    assert_eq!(m.arm[0].joint.kind, JointKind::Prismatic);
    assert!((m.arm[0].joint.axis - Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-15);
}

#[test]
fn undeclared_end_effector_is_the_unique_leaf() {
    let text = edit(r#"<end_effector link="ee"/>"#, "");
    let m = parse(&text).unwrap();
    assert_eq!(m.end_effector.link, "ee");
}

#[test]
fn held_object_inertia_is_split_from_the_last_link() {
    let text = edit(
        r#"<link name="ee"/>"#,
        r#"<link name="ee"><inertial><origin xyz="0.01 0 0"/><mass value="0.5"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>"#,
    );
    let m = parse(&text).unwrap();
    assert!((m.end_effector.object.mass - 0.5).abs() < 1e-15);
    assert!((m.end_effector.object.com - Vector3::new(0.01, 0.0, 0.0)).norm() < 1e-15);
    assert!((m.arm[1].body.inertia.mass - 0.2).abs() < 1e-15);
    assert!((m.total_mass() - 3.04).abs() < 1e-12);
}

// ---- one test per defect ----------------------------------------------------------------

#[test]
fn rejects_malformed_xml() {
    let kind = rejects(&template().replace("</robot>", ""), &[]);
    assert!(matches!(kind, UrdfErrorKind::Xml(_)));
}

#[test]
fn rejects_several_roots() {
    let text = edit(
        r#"<link name="ee"/>"#,
        r#"<link name="ee"/><link name="stray"/>"#,
    );
    let kind = rejects(&text, &["'base_link'", "'stray'"]);
    assert!(matches!(kind, UrdfErrorKind::SeveralRoots(_)));
}

#[test]
fn rejects_a_cycle() {
    // base_link stays the root; link1 → link2 → link1 is a loop disconnected from it.
    let text = edit(
        r#"<joint name="joint1" type="revolute">
    <origin xyz="0 0 -0.08" rpy="0 1.5707963267948966 0"/>
    <parent link="base_link"/>"#,
        r#"<joint name="joint1" type="revolute">
    <origin xyz="0 0 -0.08" rpy="0 1.5707963267948966 0"/>
    <parent link="link2"/>"#,
    );
    let kind = rejects(&text, &["cycle"]);
    assert!(matches!(kind, UrdfErrorKind::Cycle(_)));
}

#[test]
fn rejects_a_moving_link_without_inertial_data() {
    let text = template().replace(
        r#"<link name="link2">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0.3 0.2 0.1"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0008"/>
    </inertial>
  </link>"#,
        r#"<link name="link2"/>"#,
    );
    let kind = rejects(&text, &["'link2'", "no inertial"]);
    assert!(matches!(kind, UrdfErrorKind::NoInertia(_)));
}

#[test]
fn rejects_zero_and_negative_mass() {
    for mass in ["0", "-0.3"] {
        let text = edit(
            r#"<mass value="0.3"/>"#,
            &format!(r#"<mass value="{mass}"/>"#),
        );
        let kind = rejects(&text, &["'link1'", "mass"]);
        assert!(matches!(kind, UrdfErrorKind::BadMass { .. }));
    }
}

#[test]
fn rejects_inertia_not_positive_definite() {
    let text = edit(
        r#"<inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>"#,
        r#"<inertia ixx="0.001" ixy="0.002" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>"#,
    );
    let kind = rejects(&text, &["'link1'", "positive definite"]);
    assert!(matches!(kind, UrdfErrorKind::BadInertia { .. }));
}

#[test]
fn rejects_inertia_breaking_the_triangle_inequality() {
    let text = edit(
        r#"<inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>"#,
        r#"<inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.001"/>"#,
    );
    let kind = rejects(&text, &["'link1'", "triangle"]);
    assert!(matches!(kind, UrdfErrorKind::BadInertia { .. }));
}

#[test]
fn rejects_a_zero_axis() {
    let text = edit(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let kind = rejects(&text, &["'joint1'", "axis"]);
    assert!(matches!(kind, UrdfErrorKind::ZeroAxis(_)));
}

#[test]
fn rejects_nan_and_infinity() {
    for (from, to, who) in [
        (
            r#"<mass value="0.3"/>"#,
            r#"<mass value="NaN"/>"#,
            "'link1'",
        ),
        (
            r#"<origin xyz="0.2 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="0.2 inf 0" rpy="0 0 0"/>"#,
            "'joint2'",
        ),
        (
            r#"<axis xyz="0 1 0"/>"#,
            r#"<axis xyz="0 nan 0"/>"#,
            "'joint1'",
        ),
        (r#"ixx="0.03""#, r#"ixx="nan""#, "'base_link'"),
    ] {
        let kind = rejects(&edit(from, to), &[who, "finite"]);
        assert!(matches!(kind, UrdfErrorKind::NonFinite { .. }), "{kind:?}");
    }
}

#[test]
fn rejects_unsupported_joint_types() {
    for t in ["floating", "planar"] {
        let text = edit(
            r#"<joint name="joint2" type="revolute">"#,
            &format!(r#"<joint name="joint2" type="{t}">"#),
        );
        let kind = rejects(&text, &["'joint2'", t]);
        assert!(matches!(kind, UrdfErrorKind::UnsupportedJoint { .. }));
    }
}

#[test]
fn rejects_fewer_than_four_rotors() {
    let t = template();
    let start = t.find(r#"<link name="rotor_3">"#).unwrap();
    let end = t.find("</aerovdc>").unwrap();
    let rest = t[start..end].replace(
        r#"<rotor joint="rotor_3_joint" kT="1e-5" kQ="1.6e-7" direction="cw"/>"#,
        "",
    );
    let rest = &rest[rest.find("<aerovdc>").unwrap()..];
    let text = format!("{}{}{}", &t[..start], rest, &t[end..]);
    let kind = rejects(&text, &["3 rotor"]);
    assert!(matches!(kind, UrdfErrorKind::TooFewRotors { found: 3 }));
    // An undeclared rotor joint looks like a second arm joint on the base: the error says so.
    let text = edit(
        r#"<rotor joint="rotor_3_joint" kT="1e-5" kQ="1.6e-7" direction="cw"/>"#,
        "",
    );
    let kind = rejects(&text, &["'rotor_3_joint'", "declare them"]);
    assert!(matches!(kind, UrdfErrorKind::ArmNotSerial { .. }));
}

#[test]
fn rejects_rotor_axes_that_are_not_parallel() {
    let t = template();
    let i = t.find(r#"<child link="rotor_2"/>"#).unwrap();
    let j = i + t[i..].find(r#"<axis xyz="0 0 1"/>"#).unwrap();
    let text = format!(
        "{}<axis xyz=\"0 0.1 1\"/>{}",
        &t[..j],
        &t[j + r#"<axis xyz="0 0 1"/>"#.len()..]
    );
    let kind = rejects(&text, &["'rotor_2_joint'", "parallel"]);
    assert!(matches!(kind, UrdfErrorKind::RotorAxesNotParallel { .. }));
    // Opposite sense is not parallel thrust either.
    let text = format!(
        "{}<axis xyz=\"0 0 -1\"/>{}",
        &t[..j],
        &t[j + r#"<axis xyz="0 0 1"/>"#.len()..]
    );
    rejects(&text, &["'rotor_2_joint'", "parallel"]);
}

#[test]
fn rejects_missing_links_duplicates_and_second_parents() {
    let kind = rejects(
        &edit(r#"<child link="ee"/>"#, r#"<child link="eee"/>"#),
        &["'ee_fixed'", "'eee'"],
    );
    assert!(matches!(kind, UrdfErrorKind::MissingLink { .. }));
    let kind = rejects(
        &edit(
            r#"<link name="ee"/>"#,
            r#"<link name="ee"/><link name="ee"/>"#,
        ),
        &["'ee'"],
    );
    assert!(matches!(kind, UrdfErrorKind::DuplicateLink(_)));
    let kind = rejects(
        &edit(r#"<child link="ee"/>"#, r#"<child link="link2"/>"#),
        &["'link2'", "several"],
    );
    assert!(matches!(kind, UrdfErrorKind::SeveralParents { .. }));
}

#[test]
fn rejects_bad_rotor_declarations() {
    let kind = rejects(
        &edit(r#"joint="rotor_0_joint""#, r#"joint="rotor_9_joint""#),
        &["'rotor_9_joint'"],
    );
    assert!(matches!(kind, UrdfErrorKind::RotorJointNotFound { .. }));
    let kind = rejects(
        &edit(
            r#"kT="1e-5" kQ="1.6e-7" direction="ccw" max_speed"#,
            r#"kT="-1e-5" kQ="1.6e-7" direction="ccw" max_speed"#,
        ),
        &["'rotor_0_joint'", "kT"],
    );
    assert!(matches!(kind, UrdfErrorKind::BadRotorParameter { .. }));
    let kind = rejects(
        &edit(r#"direction="cw"/>"#, r#"direction="sideways"/>"#),
        &["'rotor_1_joint'", "sideways"],
    );
    assert!(matches!(kind, UrdfErrorKind::BadRotorParameter { .. }));
    let kind = rejects(
        &edit(r#"direction="cw"/>"#, r#"/>"#),
        &["'rotor_1_joint'", "direction"],
    );
    assert!(matches!(kind, UrdfErrorKind::BadRotorParameter { .. }));
    let kind = rejects(
        &edit(r#"max_speed="1000""#, r#"max_speeed="1000""#),
        &["max_speeed"],
    );
    assert!(matches!(kind, UrdfErrorKind::Extension(_)));
    // A rotor on the arm.
    let kind = rejects(
        &edit(
            r#"<parent link="base_link"/>
    <child link="rotor_0"/>"#,
            r#"<parent link="link2"/>
    <child link="rotor_0"/>"#,
        ),
        &["'rotor_0_joint'", "'link2'"],
    );
    assert!(matches!(kind, UrdfErrorKind::RotorNotOnBase { .. }));
}

#[test]
fn rejects_a_branching_arm() {
    let text = edit(
        r#"<link name="ee"/>"#,
        r#"<link name="ee"/>
  <link name="branch"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="branch_joint" type="revolute">
    <parent link="link1"/><child link="branch"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>"#,
    );
    let kind = rejects(&text, &["'link1'", "'joint2'", "'branch_joint'"]);
    assert!(matches!(kind, UrdfErrorKind::ArmNotSerial { .. }));
}

#[test]
fn rejects_end_effector_problems() {
    let kind = rejects(
        &edit(
            r#"<end_effector link="ee"/>"#,
            r#"<end_effector link="gripper"/>"#,
        ),
        &["'gripper'"],
    );
    assert!(matches!(kind, UrdfErrorKind::EndEffectorNotFound(_)));
    let kind = rejects(
        &edit(
            r#"<end_effector link="ee"/>"#,
            r#"<end_effector link="battery"/>"#,
        ),
        &["'battery'", "'link2'"],
    );
    assert!(matches!(kind, UrdfErrorKind::EndEffectorNotOnArm { .. }));
    let text = edit(r#"<end_effector link="ee"/>"#, "").replace(
        r#"<link name="ee"/>"#,
        r#"<link name="ee"/><link name="camera"/>
  <joint name="camera_fixed" type="fixed"><parent link="link2"/><child link="camera"/></joint>"#,
    );
    let kind = rejects(&text, &["'camera'", "'ee'", "<end_effector"]);
    assert!(matches!(kind, UrdfErrorKind::EndEffectorAmbiguous { .. }));
}

// ---- RotorS ------------------------------------------------------------------------------

fn motor_model(i: usize, dir: &str) -> String {
    format!(
        r#"<gazebo>
    <plugin name="hex_motor_{i}_model" filename="librotors_gazebo_motor_model.so">
      <robotNamespace>hex</robotNamespace>
      <jointName>rotor_{i}_joint</jointName>
      <linkName>rotor_{i}</linkName>
      <turningDirection>{dir}</turningDirection>
      <timeConstantUp>0.0125</timeConstantUp>
      <timeConstantDown>0.025</timeConstantDown>
      <maxRotVelocity>838</maxRotVelocity>
      <motorConstant>8.54858e-06</motorConstant>
      <momentConstant>0.016</momentConstant>
      <motorNumber>{n}</motorNumber>
    </plugin>
  </gazebo>"#,
        n = 3 - i
    )
}

#[test]
fn rotors_s_motor_model_blocks_are_read() {
    let gazebo: String = (0..4)
        .map(|i| motor_model(i, if i % 2 == 0 { "ccw" } else { "cw" }))
        .collect();
    let t = template();
    let start = t.find("<aerovdc>").unwrap();
    let end = t.find("</aerovdc>").unwrap() + "</aerovdc>".len();
    let text = format!(
        "{}{}\n  <aerovdc><end_effector link=\"ee\"/></aerovdc>{}",
        &t[..start],
        gazebo,
        &t[end..]
    );
    let m = parse(&text).unwrap();
    // Ordered by motorNumber (3 − i).
    let order: Vec<&str> = m.rotors.iter().map(|r| r.joint.name.as_str()).collect();
    assert_eq!(
        order,
        [
            "rotor_3_joint",
            "rotor_2_joint",
            "rotor_1_joint",
            "rotor_0_joint"
        ]
    );
    let r = &m.rotors[0];
    assert_eq!(r.k_thrust, 8.54858e-06);
    assert!((r.k_drag - 0.016 * 8.54858e-06).abs() < 1e-20);
    assert_eq!(r.direction, SpinDirection::Cw);
    assert_eq!(r.max_speed, Some(838.0));
    assert_eq!(r.time_constant_up, Some(0.0125));
    // The extension overrides one field of a gazebo-declared rotor.
    let text2 = text.replace(
        "<aerovdc><end_effector link=\"ee\"/></aerovdc>",
        "<aerovdc><end_effector link=\"ee\"/><rotor joint=\"rotor_0_joint\" kQ=\"2e-7\"/></aerovdc>",
    );
    let m2 = parse(&text2).unwrap();
    let r0 = m2
        .rotors
        .iter()
        .find(|r| r.joint.name == "rotor_0_joint")
        .unwrap();
    assert_eq!(r0.k_drag, 2e-7);
    assert_eq!(r0.k_thrust, 8.54858e-06);
    // Two gazebo blocks for one joint are an error.
    let text3 = text.replace("</robot>", &format!("{}\n</robot>", motor_model(0, "ccw")));
    let kind = rejects(&text3, &["'rotor_0_joint'", "twice"]);
    assert!(matches!(kind, UrdfErrorKind::RotorDeclaredTwice { .. }));
}

#[test]
fn locked_revolute_joints_are_fixed() {
    // RotorS mounts its IMU with a revolute joint whose limits are both 0.
    let text = edit(
        r#"<link name="ee"/>"#,
        r#"<link name="ee"/>
  <link name="imu_link"><inertial><mass value="0.015"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="imu_joint" type="revolute">
    <origin xyz="0 0 0.01"/><parent link="base_link"/><child link="imu_link"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0" effort="0" velocity="0"/>
  </joint>"#,
    );
    let m = parse(&text).unwrap();
    assert_eq!(m.n_arm(), 2);
    assert!(m.base.merged_links.contains(&"imu_link".to_string()));
    assert!(m.joint_names().all(|j| j != "imu_joint"));
}

// ---- randomized mutation: never a panic ---------------------------------------------------

#[test]
fn random_mutations_never_panic() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x5eed);
    let mut sources = vec![template()];
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/robots")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "urdf") {
            sources.push(std::fs::read_to_string(path).unwrap());
        }
    }
    let tokens = [
        "NaN",
        "-1",
        "0",
        "inf",
        "1e308",
        "<",
        ">",
        "\"",
        "/>",
        "</link>",
        "<joint",
        " ",
        "rotor_0_joint",
        "fixed",
        "ee",
    ];
    let (mut ok, mut err) = (0usize, 0usize);
    for case in 0..3000 {
        let mut text = sources[case % sources.len()].clone().into_bytes();
        for _ in 0..rng.random_range(1..4) {
            if text.is_empty() {
                break;
            }
            let at = rng.random_range(0..text.len());
            match rng.random_range(0..4) {
                0 => {
                    let len = rng.random_range(1..64).min(text.len() - at);
                    text.drain(at..at + len);
                }
                1 => {
                    let tok = tokens[rng.random_range(0..tokens.len())];
                    text.splice(at..at, tok.bytes());
                }
                2 => text[at] = rng.random_range(32..127),
                _ => {
                    // Replace a number-looking run with a token.
                    let end = (at..text.len())
                        .find(|&k| !(text[k] as char).is_ascii_digit() && text[k] != b'.')
                        .unwrap_or(text.len());
                    let tok = tokens[rng.random_range(0..4)];
                    text.splice(at..end, tok.bytes());
                }
            }
        }
        let text = String::from_utf8_lossy(&text).into_owned();
        match std::panic::catch_unwind(|| parse(&text)) {
            Ok(Ok(_)) => ok += 1,
            Ok(Err(e)) => {
                assert!(e.to_string().starts_with("robots/test_case.urdf: "));
                err += 1
            }
            Err(_) => panic!("the front-end panicked on:\n{text}"),
        }
    }
    assert!(
        err > 1000,
        "mutations should mostly be rejected ({ok} accepted, {err} rejected)"
    );
}
