//! A Rerun recording read back: what the viewer would show, for the tests that compare it with
//! the CSV (`viewer_recording`) or with another recording of the same run (`python`).

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::BTreeMap;

/// Per entity path: (time ns, values) of every row, and whether it was logged static.
pub type Columns = BTreeMap<String, Vec<(i64, Vec<f64>)>>;

/// Every message of the recording at `path`: the entity paths (with whether each was logged
/// static; blueprint entities as `blueprint:PATH`), and per entity the scalar, translation and
/// rotation rows on the `sim_time` timeline.
pub fn decode(path: &std::path::Path) -> (BTreeMap<String, bool>, Columns, Columns, Columns) {
    let file = std::fs::File::open(path).unwrap();
    let (mut entities, mut scalars, mut translations, mut rotations) = (
        BTreeMap::new(),
        Columns::new(),
        Columns::new(),
        Columns::new(),
    );
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let msg = msg.unwrap();
        let LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(arrow).unwrap();
        if store.kind() != rerun::external::re_log_types::StoreKind::Recording {
            entities.insert(format!("blueprint:{}", chunk.entity_path()), true);
            continue;
        }
        let path = chunk.entity_path().to_string();
        entities.insert(path.clone(), chunk.is_static());
        let times: Vec<i64> = chunk
            .timelines()
            .iter()
            .find(|(n, _)| n.as_str() == "sim_time")
            .map(|(_, c)| c.times_raw().to_vec())
            .unwrap_or_default();
        let scalar_id = rerun::Scalars::descriptor_scalars().component;
        for (i, row) in chunk.iter_slices::<f64>(scalar_id).enumerate() {
            scalars
                .entry(path.clone())
                .or_default()
                .push((times.get(i).copied().unwrap_or(-1), row.to_vec()));
        }
        let tr_id = rerun::Transform3D::descriptor_translation().component;
        for (i, row) in chunk.iter_slices::<[f32; 3]>(tr_id).enumerate() {
            let v: Vec<f64> = row
                .iter()
                .flat_map(|t| t.iter().map(|x| f64::from(*x)))
                .collect();
            translations
                .entry(path.clone())
                .or_default()
                .push((times.get(i).copied().unwrap_or(-1), v));
        }
        let q_id = rerun::Transform3D::descriptor_quaternion().component;
        for (i, row) in chunk.iter_slices::<[f32; 4]>(q_id).enumerate() {
            let v: Vec<f64> = row
                .iter()
                .flat_map(|q| q.iter().map(|x| f64::from(*x)))
                .collect();
            rotations
                .entry(path.clone())
                .or_default()
                .push((times.get(i).copied().unwrap_or(-1), v));
        }
    }
    (entities, scalars, translations, rotations)
}
