//! URDF robot descriptions: reading and validation into an immutable [`UrdfRobot`] (its types
//! live in the model layer, `crate::model::description`), the input the spatial model is built
//! from. A URDF scenario's `robot.urdf` names the file (`super::spatial`).
//!
//! What it provides, in the URDF standard's conventions:
//! * the root link is the base (free-floating, no joint to the world);
//! * every link's mass and inertia tensor about its CoM, expressed in the link frame (the
//!   `<inertial>` `rpy` already applied: `I_link = R I Rᵀ`);
//! * every joint's `<origin>` as a rotation `R = Rz(yaw)·Ry(pitch)·Rx(roll)` and a translation
//!   (the joint frame in the parent link's frame), its unit axis (`<axis>` defaults to (1, 0, 0)
//!   and is normalized), and its `<limit>` lower/upper values for revolute joints;
//! * the bodies: links joined by `fixed` joints are welded into one rigid body whose frame is
//!   the frame of its link nearest the root, with the welded masses, CoM and inertia tensors
//!   (parallel-axis theorem) added up in that frame;
//! * per arm, for the tip link names the caller gives, the movable (revolute or continuous)
//!   joints from the root to the tip, and the tip link's own frame in its body's frame (a
//!   welded tip keeps its frame).
//!
//! `<dynamics>`, `<visual>`, `<collision>`, `<material>`, `<transmission>` and any other
//! element are ignored. Values are SI units and radians.
//!
//! Errors ([`Error::Read`] for a missing file, [`Error::Syntax`] for a file that is not UTF-8 or
//! not well-formed XML, [`Error::Urdf`] for everything else) name the file and the element:
//! * a joint type other than revolute, continuous or fixed, and any `<mimic>`;
//! * a zero or non-finite axis; a value that is not a number, or the wrong count of numbers;
//! * a missing or duplicate link or joint name, a joint naming a link that does not exist;
//! * a negative mass, or an inertia tensor that is not positive semidefinite or whose
//!   principal moments break the triangle inequality (the six URDF attributes make the tensor
//!   symmetric by construction);
//! * a link with two parents, a second root, a cycle;
//! * an unknown tip, an arm with no movable joint, a joint shared by two arms, a movable joint
//!   on no arm's chain.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
pub use crate::model::description::{
    Arm, Body, Inertial, Joint, JointType, Link, Mat3, Pose, UrdfRobot, rpy_matrix,
};
use crate::model::spatial::algebra::rotate_tensor;

/// Relative tolerance of the inertia checks: an eigenvalue may be as low as `-TOL·λ_max` and a
/// triangle inequality may fail by `TOL·tr I`, so a tensor rounded to a few digits still passes.
pub const INERTIA_TOLERANCE: f64 = 1e-9;

impl UrdfRobot {
    /// Reads and validates the URDF file at `path`, with one arm per name in `tips`.
    pub fn read(path: &Path, tips: &[&str]) -> Result<UrdfRobot> {
        let bytes = std::fs::read(path)
            .map_err(|source| Error::Read { path: path.to_path_buf(), source })?;
        let text = String::from_utf8(bytes).map_err(|e| Error::Syntax {
            path: path.to_path_buf(),
            message: format!("not UTF-8: {e}"),
        })?;
        UrdfRobot::parse(&text, path, tips)
    }

    /// Validates the URDF text `text`; `path` only names the file in error messages.
    pub fn parse(text: &str, path: &Path, tips: &[&str]) -> Result<UrdfRobot> {
        let doc = roxmltree::Document::parse(text).map_err(|e| Error::Syntax {
            path: path.to_path_buf(),
            message: format!("malformed XML: {e}"),
        })?;
        Reader { path }.robot(&doc, tips)
    }
}

/// The element an error about arm `k`'s (0-based) tip names: `arm 1 tip 'hand'`. A URDF
/// scenario recognizes it to name its key `arms.k.tip` instead.
pub(crate) fn tip_element(k: usize, tip: &str) -> String {
    format!("arm {} tip '{tip}'", k + 1)
}

/// Mass properties of `parts` (each in its own frame, placed by its pose) in the common frame.
fn weld(parts: &[(Pose, Inertial)]) -> Inertial {
    let mass: f64 = parts.iter().map(|(_, p)| p.mass).sum();
    let mut com = [0.0; 3];
    if mass > 0.0 {
        for (pose, p) in parts {
            let c = pose.apply(p.com);
            for k in 0..3 {
                com[k] += p.mass * c[k] / mass;
            }
        }
    }
    let mut inertia = [[0.0; 3]; 3];
    for (pose, p) in parts {
        let rotated = rotate_tensor(&pose.rotation, &p.inertia);
        let c = pose.apply(p.com);
        let d = [c[0] - com[0], c[1] - com[1], c[2] - com[2]];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { d2 } else { 0.0 };
                inertia[a][b] += rotated[a][b] + p.mass * (delta - d[a] * d[b]);
            }
        }
    }
    Inertial { mass, com, inertia }
}

/// Builds [`Error::Urdf`] for one file.
struct Reader<'a> {
    path: &'a Path,
}

impl Reader<'_> {
    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Urdf {
            path: PathBuf::from(self.path),
            element: element.into(),
            message: message.into(),
        }
    }

    /// `N` finite numbers from attribute `attr` of `node`, or `default` when it is absent.
    fn numbers<const N: usize>(
        &self,
        element: &str,
        node: roxmltree::Node,
        attr: &str,
        default: Option<[f64; N]>,
    ) -> Result<[f64; N]> {
        let tag = node.tag_name().name();
        let Some(text) = node.attribute(attr) else {
            return default
                .ok_or_else(|| self.err(element, format!("<{tag}> has no `{attr}` attribute")));
        };
        let bad = || {
            let what =
                if N == 1 { "a finite number".into() } else { format!("{N} finite numbers") };
            self.err(element, format!("<{tag} {attr}=\"{text}\">: expected {what}"))
        };
        let mut out = [0.0; N];
        let mut words = text.split_whitespace();
        for slot in out.iter_mut() {
            let v: f64 = words.next().and_then(|w| w.parse().ok()).ok_or_else(bad)?;
            if !v.is_finite() {
                return Err(bad());
            }
            *slot = v;
        }
        if words.next().is_some() {
            return Err(bad());
        }
        Ok(out)
    }

    fn origin(&self, element: &str, node: roxmltree::Node) -> Result<Pose> {
        match child(node, "origin") {
            None => Ok(Pose::IDENTITY),
            Some(o) => Ok(Pose::from_xyz_rpy(
                self.numbers(element, o, "xyz", Some([0.0; 3]))?,
                self.numbers(element, o, "rpy", Some([0.0; 3]))?,
            )),
        }
    }

    fn inertial(&self, element: &str, link: roxmltree::Node) -> Result<Inertial> {
        let zero = Inertial { mass: 0.0, com: [0.0; 3], inertia: [[0.0; 3]; 3] };
        let Some(node) = child(link, "inertial") else {
            return Ok(zero);
        };
        let origin = self.origin(element, node)?;
        let mass = match child(node, "mass") {
            Some(m) => self.numbers::<1>(element, m, "value", None)?[0],
            None => 0.0,
        };
        if mass < 0.0 {
            return Err(self.err(element, format!("has a negative mass {mass} kg")));
        }
        let inertia = match child(node, "inertia") {
            None => [[0.0; 3]; 3],
            Some(i) => {
                let mut v = [0.0; 6];
                for (slot, key) in v.iter_mut().zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]) {
                    *slot = self.numbers::<1>(element, i, key, Some([0.0]))?[0];
                }
                let [xx, xy, xz, yy, yz, zz] = v;
                [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
            }
        };
        self.check_inertia(element, &inertia)?;
        Ok(Inertial {
            mass,
            com: origin.translation,
            inertia: rotate_tensor(&origin.rotation, &inertia),
        })
    }

    /// Positive semidefinite, and the principal moments obey the triangle inequality (both
    /// comparisons fail on NaN, which an overflowing tensor could produce).
    fn check_inertia(&self, element: &str, i: &Mat3) -> Result<()> {
        let m = nalgebra::Matrix3::from_fn(|a, b| i[a][b]);
        let mut l: Vec<f64> =
            nalgebra::SymmetricEigen::new(m).eigenvalues.iter().copied().collect();
        l.sort_by(f64::total_cmp);
        let scale = l[2].abs().max(l[0].abs());
        if !(l[0] >= -INERTIA_TOLERANCE * scale) {
            return Err(self.err(
                element,
                format!(
                    "inertia tensor is not positive semidefinite (principal moments {}, {}, \
                     {} kg·m²)",
                    l[0], l[1], l[2]
                ),
            ));
        }
        let trace = l[0] + l[1] + l[2];
        if !(l[0] + l[1] >= l[2] - INERTIA_TOLERANCE * trace) {
            return Err(self.err(
                element,
                format!(
                    "inertia tensor breaks the triangle inequality (principal moments {} + {} \
                     < {} kg·m²)",
                    l[0], l[1], l[2]
                ),
            ));
        }
        Ok(())
    }

    fn joint_type(&self, element: &str, node: roxmltree::Node) -> Result<JointType> {
        let Some(t) = node.attribute("type") else {
            return Err(self.err(element, "has no `type` attribute"));
        };
        match t {
            "revolute" => Ok(JointType::Revolute),
            "continuous" => Ok(JointType::Continuous),
            "fixed" => Ok(JointType::Fixed),
            other => Err(self.err(
                element,
                format!(
                    "has type `{other}`; only revolute, continuous and fixed joints are supported"
                ),
            )),
        }
    }

    fn robot(&self, doc: &roxmltree::Document, tips: &[&str]) -> Result<UrdfRobot> {
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            let tag = root.tag_name().name();
            return Err(self.err(format!("<{tag}>"), "is not a URDF file's root (<robot>)"));
        }
        let name = root.attribute("name").unwrap_or("").to_string();

        let mut links = Vec::new();
        let mut link_index: HashMap<String, usize> = HashMap::new();
        for node in root.children().filter(|n| n.has_tag_name("link")) {
            let Some(name) = node.attribute("name") else {
                let line = doc.text_pos_at(node.range().start).row;
                return Err(self.err(format!("<link> at line {line}"), "has no `name` attribute"));
            };
            let element = format!("link '{name}'");
            if link_index.insert(name.to_string(), links.len()).is_some() {
                return Err(self.err(element, "is defined twice"));
            }
            let inertial = self.inertial(&element, node)?;
            links.push(Link {
                name: name.to_string(),
                inertial,
                parent_joint: None,
                body: 0,
                in_body: Pose::IDENTITY,
            });
        }
        if links.is_empty() {
            return Err(self.err("<robot>", "has no <link>"));
        }

        let mut joints: Vec<Joint> = Vec::new();
        for node in root.children().filter(|n| n.has_tag_name("joint")) {
            let Some(name) = node.attribute("name") else {
                let line = doc.text_pos_at(node.range().start).row;
                return Err(self.err(format!("<joint> at line {line}"), "has no `name` attribute"));
            };
            let element = format!("joint '{name}'");
            if joints.iter().any(|j| j.name == name) {
                return Err(self.err(element, "is defined twice"));
            }
            let kind = self.joint_type(&element, node)?;
            if child(node, "mimic").is_some() {
                return Err(self.err(element, "has a <mimic>; mimic joints are not supported"));
            }
            let end = |tag: &str| -> Result<usize> {
                let n = child(node, tag)
                    .ok_or_else(|| self.err(&element, format!("has no <{tag}>")))?;
                let l = n.attribute("link").ok_or_else(|| {
                    self.err(&element, format!("<{tag}> has no `link` attribute"))
                })?;
                link_index.get(l).copied().ok_or_else(|| {
                    self.err(&element, format!("<{tag}> names link '{l}', which does not exist"))
                })
            };
            let parent = end("parent")?;
            let child_link = end("child")?;
            if parent == child_link {
                return Err(self.err(element, "has the same link as parent and child"));
            }
            let origin = self.origin(&element, node)?;
            let axis = match child(node, "axis") {
                None => [1.0, 0.0, 0.0],
                Some(a) => self.numbers(&element, a, "xyz", Some([1.0, 0.0, 0.0]))?,
            };
            let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            if kind.is_movable() && !(norm > 0.0 && norm.is_finite()) {
                return Err(self.err(element, "has a zero axis"));
            }
            let axis = if norm > 0.0 { axis.map(|a| a / norm) } else { axis };
            let limits = match (kind, child(node, "limit")) {
                (JointType::Revolute, Some(l)) => {
                    let lower = self.numbers::<1>(&element, l, "lower", Some([0.0]))?[0];
                    let upper = self.numbers::<1>(&element, l, "upper", Some([0.0]))?[0];
                    if lower > upper {
                        return Err(
                            self.err(element, format!("<limit> has lower {lower} > upper {upper}"))
                        );
                    }
                    Some([lower, upper])
                }
                _ => None,
            };
            let j = joints.len();
            if let Some(other) = links[child_link].parent_joint {
                return Err(self.err(
                    format!("link '{}'", links[child_link].name),
                    format!("has two parents (joints '{}' and '{name}')", joints[other].name),
                ));
            }
            links[child_link].parent_joint = Some(j);
            joints.push(Joint {
                name: name.to_string(),
                kind,
                parent,
                child: child_link,
                origin,
                axis,
                limits,
            });
        }

        let roots: Vec<usize> =
            (0..links.len()).filter(|&l| links[l].parent_joint.is_none()).collect();
        let Some(&base) = roots.first() else {
            return Err(self.err(format!("link '{}'", links[0].name), "lies on a cycle of joints"));
        };
        if let Some(&second) = roots.get(1) {
            return Err(self.err(
                format!("link '{}'", links[second].name),
                format!("is a second root (the first is '{}')", links[base].name),
            ));
        }
        // Every link reaches the root in fewer steps than there are links, or lies on a cycle.
        for start in 0..links.len() {
            let mut l = start;
            for _ in 0..=links.len() {
                match links[l].parent_joint {
                    Some(j) => l = joints[j].parent,
                    None => break,
                }
            }
            if l != base {
                return Err(
                    self.err(format!("link '{}'", links[start].name), "lies on a cycle of joints")
                );
            }
        }

        let bodies = weld_bodies(&mut links, &joints, base);
        let arms = self.arms(&links, &joints, &link_index, tips)?;
        Ok(UrdfRobot { name, base, links, joints, bodies, arms })
    }

    fn arms(
        &self,
        links: &[Link],
        joints: &[Joint],
        link_index: &HashMap<String, usize>,
        tips: &[&str],
    ) -> Result<Vec<Arm>> {
        let mut owner: Vec<Option<usize>> = vec![None; joints.len()];
        let mut arms = Vec::with_capacity(tips.len());
        for (k, tip_name) in tips.iter().enumerate() {
            let element = tip_element(k, tip_name);
            let tip = *link_index
                .get(*tip_name)
                .ok_or_else(|| self.err(&element, "is not a link of the robot"))?;
            let mut chain = Vec::new();
            let mut l = tip;
            while let Some(j) = links[l].parent_joint {
                if joints[j].kind.is_movable() {
                    chain.push(j);
                }
                l = joints[j].parent;
            }
            chain.reverse();
            if chain.is_empty() {
                return Err(self.err(element, "has no movable joint between it and the root"));
            }
            for &j in &chain {
                if let Some(other) = owner[j] {
                    return Err(self.err(
                        format!("joint '{}'", joints[j].name),
                        format!("is shared by arms {} and {}", other + 1, k + 1),
                    ));
                }
                owner[j] = Some(k);
            }
            arms.push(Arm { tip, joints: chain });
        }
        if let Some(j) =
            (0..joints.len()).find(|&j| joints[j].kind.is_movable() && owner[j].is_none())
        {
            return Err(self.err(format!("joint '{}'", joints[j].name), "is on no arm's chain"));
        }
        Ok(arms)
    }
}

/// Groups the links into bodies (fixed joints weld), sets each link's body and pose in it, and
/// returns the bodies with their welded mass properties: the base first, then breadth-first
/// from the root.
fn weld_bodies(links: &mut [Link], joints: &[Joint], base: usize) -> Vec<Body> {
    let mut bodies = vec![Body { link: base, joint: None, inertial: links[base].inertial }];
    // links in an order where every parent comes before its children
    let mut order = vec![base];
    let mut i = 0;
    while i < order.len() {
        let l = order[i];
        order.extend(joints.iter().filter(|j| j.parent == l).map(|j| j.child));
        i += 1;
    }
    links[base].body = 0;
    links[base].in_body = Pose::IDENTITY;
    for &l in &order[1..] {
        let Some(j) = links[l].parent_joint else { continue };
        let joint = &joints[j];
        if joint.kind.is_movable() {
            links[l].body = bodies.len();
            links[l].in_body = Pose::IDENTITY;
            bodies.push(Body { link: l, joint: Some(j), inertial: links[l].inertial });
        } else {
            let (body, in_body) = (links[joint.parent].body, links[joint.parent].in_body);
            links[l].body = body;
            links[l].in_body = in_body.compose(&joint.origin);
        }
    }
    for (b, body) in bodies.iter_mut().enumerate() {
        let parts: Vec<(Pose, Inertial)> =
            links.iter().filter(|l| l.body == b).map(|l| (l.in_body, l.inertial)).collect();
        body.inertial = weld(&parts);
    }
    bodies
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(tag))
}
