//! How many output locations a vertex stage's SPIR-V uses: the guard in front
//! of lavapipe, which crashes (instead of failing) on a pipeline with more
//! varying locations than it offers. GL packs varyings into components;
//! Vulkan gives each array element and matrix column a location of its own,
//! so piglit's varying-packing tests need more than a Vulkan device has.
//!
//! In: SPIR-V words. Out: one past the highest location any `Output`
//! variable covers (arrays and matrices counted whole; gl_PerVertex's
//! built-ins have none). A module this walk cannot read counts as 0: the
//! compiler validated it, and the guard then leaves it to the driver.

use std::collections::HashMap;

const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_POINTER: u32 = 32;
const OP_CONSTANT: u32 = 43;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const DECORATION_LOCATION: u32 = 30;
const STORAGE_OUTPUT: u32 = 3;

/// Locations a value of type `id` takes.
fn slots(id: u32, types: &HashMap<u32, (u32, Vec<u32>)>, constants: &HashMap<u32, u32>) -> u32 {
    match types.get(&id) {
        Some((OP_TYPE_ARRAY, ops)) if ops.len() >= 2 => {
            let n = constants.get(&ops[1]).copied().unwrap_or(1);
            n.saturating_mul(slots(ops[0], types, constants))
        }
        Some((OP_TYPE_MATRIX, ops)) if ops.len() >= 2 => ops[1],
        Some((OP_TYPE_VECTOR, _)) | None | Some(_) => 1,
    }
}

/// One past the highest output location of the module.
pub fn output_locations(spv: &[u32]) -> u32 {
    let mut types: HashMap<u32, (u32, Vec<u32>)> = HashMap::new();
    let mut constants = HashMap::new();
    let mut locations = HashMap::new();
    let mut outputs = Vec::new();
    let mut i = 5;
    while i < spv.len() {
        let (count, op) = ((spv[i] >> 16) as usize, spv[i] & 0xffff);
        if count == 0 || i + count > spv.len() {
            return 0;
        }
        let w = &spv[i + 1..i + count];
        match op {
            OP_TYPE_VECTOR | OP_TYPE_MATRIX | OP_TYPE_ARRAY if !w.is_empty() => {
                types.insert(w[0], (op, w[1..].to_vec()));
            }
            OP_TYPE_POINTER if w.len() >= 3 => {
                types.insert(w[0], (op, w[1..].to_vec()));
            }
            OP_CONSTANT if w.len() >= 3 => {
                constants.insert(w[1], w[2]);
            }
            OP_DECORATE if w.len() >= 3 && w[1] == DECORATION_LOCATION => {
                locations.insert(w[0], w[2]);
            }
            OP_VARIABLE if w.len() >= 3 && w[2] == STORAGE_OUTPUT => outputs.push((w[0], w[1])),
            _ => {}
        }
        i += count;
    }
    outputs
        .iter()
        .filter_map(|(pointer_ty, var)| {
            let loc = *locations.get(var)?;
            let pointee = match types.get(pointer_ty) {
                Some((OP_TYPE_POINTER, ops)) => ops[1],
                _ => return None,
            };
            Some(loc.saturating_add(slots(pointee, &types, &constants)))
        })
        .max()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inst(op: u32, words: &[u32]) -> Vec<u32> {
        let mut v = vec![((words.len() as u32 + 1) << 16) | op];
        v.extend_from_slice(words);
        v
    }

    #[test]
    fn an_output_array_counts_every_element() {
        let mut spv = vec![0x0723_0203, 0x0001_0000, 0, 100, 0];
        spv.extend(inst(OP_DECORATE, &[10, DECORATION_LOCATION, 2]));
        spv.extend(inst(OP_DECORATE, &[11, DECORATION_LOCATION, 0]));
        spv.extend(inst(OP_CONSTANT, &[1, 3, 126]));
        spv.extend(inst(OP_TYPE_ARRAY, &[4, 2, 3]));
        spv.extend(inst(OP_TYPE_POINTER, &[5, STORAGE_OUTPUT, 4]));
        spv.extend(inst(OP_TYPE_POINTER, &[6, STORAGE_OUTPUT, 2]));
        spv.extend(inst(OP_VARIABLE, &[5, 10, STORAGE_OUTPUT]));
        spv.extend(inst(OP_VARIABLE, &[6, 11, STORAGE_OUTPUT]));
        assert_eq!(output_locations(&spv), 128);
        assert_eq!(output_locations(&spv[..7]), 0);
    }
}
