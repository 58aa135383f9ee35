//! The rigid bodies in the frames: one `frames/bodies_NNNNN.vtu` per frame (a triangle surface per
//! body — its shape, or for a body given by its inertia tensor the box of equal second moments —
//! with a `body` cell index and the `displacement` of each vertex) listed in `bodies.pvd`, so
//! ParaView opens the sheet's `series.pvd` and the bodies' series side by side. Written only when
//! the scene built bodies; the sheet's frames are unchanged.

use crate::error::Result;
use crate::files::{self, push_number, Series};
use ancf_element::Vec3;
use origami_scene::BuiltScene;
use rigid_body::PlacedBody;
use std::fmt::Write;
use std::path::Path;

/// Circle segments of a cylinder or sphere surface.
const SEGMENTS: usize = 24;

/// Each body's surface as material points (their initial positions) and triangles.
pub(crate) struct BodyFrames {
    bodies: Vec<(PlacedBody, Vec<Vec3>, Vec<[usize; 3]>)>,
    series: Option<Series>,
}

impl BodyFrames {
    pub(crate) fn new(built: &BuiltScene) -> Self {
        let bodies = built
            .bodies
            .iter()
            .map(|b| {
                let p = &b.placed;
                let shape = p.shape.unwrap_or_else(|| p.properties.equivalent_box());
                let surface = shape.surface(SEGMENTS);
                let center = p.point_reference + p.body.offset();
                let points = surface.points.iter().map(|x| center + x).collect();
                (p.clone(), points, surface.triangles)
            })
            .collect();
        BodyFrames { bodies, series: None }
    }

    /// Write frame `index` of the bodies at time `t` from a full state (nothing without bodies).
    pub(crate) fn write(&mut self, dir: &Path, index: usize, full: &[Vec3], t: f64) -> Result<()> {
        if self.bodies.is_empty() {
            return Ok(());
        }
        let name = format!("frames/bodies_{index:05}.vtu");
        files::write_file(&dir.join(&name), self.vtu(full, t).as_bytes())?;
        let series = match &mut self.series {
            Some(s) => s,
            None => self.series.insert(Series::create(&dir.join("bodies.pvd"))?),
        };
        series.add(t, &name)
    }

    /// The ASCII VTK UnstructuredGrid of the body surfaces (VTK_TRIANGLE cells).
    fn vtu(&self, full: &[Vec3], t: f64) -> String {
        let np: usize = self.bodies.iter().map(|b| b.1.len()).sum();
        let nc: usize = self.bodies.iter().map(|b| b.2.len()).sum();
        let mut s = String::with_capacity(64 * (np + nc) + 1024);
        s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <UnstructuredGrid>\n    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">");
        push_number(&mut s, t);
        let _ =
            write!(s, "</DataArray>\n    </FieldData>\n    <Piece NumberOfPoints=\"{np}\" NumberOfCells=\"{nc}\">\n");
        let vectors = |s: &mut String, name: &str, f: &dyn Fn(&PlacedBody, &Vec3) -> Vec3| {
            let _ = writeln!(
                s,
                "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
            );
            for (body, points, _) in &self.bodies {
                for x in points {
                    let y = f(body, x);
                    for c in 0..3 {
                        s.push(' ');
                        push_number(s, y[c]);
                    }
                }
            }
            s.push_str("\n        </DataArray>\n");
        };
        s.push_str("      <PointData Vectors=\"displacement\">\n");
        vectors(&mut s, "displacement", &|b, x| b.point(full, *x) - x);
        s.push_str("      </PointData>\n      <CellData Scalars=\"body\">\n        <DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">\n");
        for (i, (_, _, triangles)) in self.bodies.iter().enumerate() {
            for _ in triangles {
                let _ = write!(s, " {i}");
            }
        }
        s.push_str("\n        </DataArray>\n      </CellData>\n      <Points>\n");
        vectors(&mut s, "Points", &|b, x| b.point(full, *x));
        s.push_str("      </Points>\n      <Cells>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
        let mut base = 0;
        for (_, points, triangles) in &self.bodies {
            for t in triangles {
                let _ = write!(s, " {} {} {}", base + t[0], base + t[1], base + t[2]);
            }
            base += points.len();
        }
        s.push_str("\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
        for k in 1..=nc {
            let _ = write!(s, " {}", 3 * k);
        }
        s.push_str("\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
        for _ in 0..nc {
            s.push_str(" 5");
        }
        s.push_str("\n        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        s
    }
}
