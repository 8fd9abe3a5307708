//! Checks a COLLADA document before `mesh-loader` reads it. mesh-loader
//! 0.1.13 trusts a file's counts, strides, references and indices (it
//! panics on an accessor larger than its array, an index past its source or
//! a stride of 0, reserves whatever a `count` says, and recurses once per
//! nested element), so every number it relies on is checked here first.

use std::collections::HashMap;

use roxmltree::{Document, Node};

/// Deepest element nesting accepted (real COLLADA files are a few dozen deep).
pub const MAX_DEPTH: usize = 256;

/// Element nesting depth of XML text, counted without building a tree
/// (comments, CDATA, processing instructions and declarations skipped);
/// `Err` as soon as it passes `limit`.
fn check_depth(bytes: &[u8], limit: usize) -> Result<(), String> {
    let mut depth = 0usize;
    let mut i = 0;
    let skip_to = |from: usize, end: &[u8]| {
        bytes[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(bytes.len(), |k| from + k + end.len())
    };
    while let Some(k) = bytes[i..].iter().position(|&b| b == b'<') {
        let at = i + k;
        let rest = &bytes[at..];
        if rest.starts_with(b"<!--") {
            i = skip_to(at + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_to(at + 9, b"]]>");
        } else if rest.starts_with(b"<?") || rest.starts_with(b"<!") {
            i = skip_to(at + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_to(at + 2, b">");
        } else {
            // An opening tag; quoted attribute values may hold '>'.
            let mut j = at + 1;
            let mut quote = None;
            while j < bytes.len() {
                match (quote, bytes[j]) {
                    (None, q @ (b'"' | b'\'')) => quote = Some(q),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            if j < bytes.len() && bytes[j - 1] != b'/' {
                depth += 1;
                if depth > limit {
                    return Err(format!(
                        "elements are nested more than {limit} deep; refused (the COLLADA reader recurses once per level)"
                    ));
                }
            }
            i = (j + 1).min(bytes.len());
        }
    }
    Ok(())
}

/// A `<source>`'s accessor: how many items, of how many values each.
struct Accessor {
    count: u64,
    stride: u64,
    /// Parameters of type float.
    floats: usize,
}

fn attr_u64(node: Node, name: &str, default: Option<u64>) -> Result<u64, String> {
    match node.attribute(name) {
        Some(v) => v
            .trim()
            .parse::<u64>()
            .map_err(|_| format!("<{} {name}=\"{v}\"> is not a count", node.tag_name().name())),
        None => {
            default.ok_or_else(|| format!("<{}> has no '{name}' attribute", node.tag_name().name()))
        }
    }
}

fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(name))
}

fn id_ref<'a>(node: Node<'a, '_>, attr: &str) -> Result<&'a str, String> {
    let v = node
        .attribute(attr)
        .ok_or_else(|| format!("<{}> has no '{attr}'", node.tag_name().name()))?;
    v.strip_prefix('#').ok_or_else(|| {
        format!(
            "<{} {attr}=\"{v}\">: only references within the file ('#id') are read",
            node.tag_name().name()
        )
    })
}

/// Reads a `<source>`'s accessor and checks it fits its array.
fn accessor(source: Node, ids: &HashMap<&str, Node>) -> Result<Accessor, String> {
    let name = source.attribute("id").unwrap_or("?");
    let acc = child(source, "technique_common")
        .and_then(|t| child(t, "accessor"))
        .ok_or_else(|| format!("source '{name}' has no <technique_common><accessor>"))?;
    let count = attr_u64(acc, "count", None)?;
    let stride = attr_u64(acc, "stride", Some(1))?;
    let offset = attr_u64(acc, "offset", Some(0))?;
    if stride == 0 {
        return Err(format!("source '{name}': accessor stride 0"));
    }
    let array_id = id_ref(acc, "source")?;
    let array = ids.get(array_id).ok_or_else(|| {
        format!("source '{name}': accessor names '#{array_id}', which is not in the file")
    })?;
    if !array.has_tag_name("float_array") {
        return Err(format!(
            "source '{name}': accessor names <{}>; only float arrays are read",
            array.tag_name().name()
        ));
    }
    let values = array.text().unwrap_or("").split_ascii_whitespace().count() as u64;
    let declared = attr_u64(*array, "count", None)?;
    if declared > values {
        return Err(format!(
            "float_array '{array_id}' says count=\"{declared}\" but holds {values} values"
        ));
    }
    let needed = count
        .checked_mul(stride)
        .and_then(|n| n.checked_add(offset))
        .filter(|&n| n <= values)
        .ok_or_else(|| {
            format!(
                "source '{name}': accessor of {count} items × stride {stride} (offset {offset}) needs more than the {values} values of '{array_id}'"
            )
        })?;
    debug_assert!(needed <= values);
    let floats = acc
        .children()
        .filter(|p| p.has_tag_name("param") && p.attribute("type") == Some("float"))
        .count();
    Ok(Accessor {
        count,
        stride,
        floats,
    })
}

/// The items a primitive's input may index: its accessor, checked for the
/// values mesh-loader takes from each item.
fn input_items(input: Node, mesh: Node, ids: &HashMap<&str, Node>) -> Result<Option<u64>, String> {
    let semantic = input.attribute("semantic").unwrap_or("");
    let target = id_ref(input, "source")?;
    let node = ids
        .get(target)
        .ok_or_else(|| format!("input {semantic} names '#{target}', which is not in the file"))?;
    let (source, needs) = match semantic {
        "VERTEX" => {
            if node.parent() != Some(mesh) || !node.has_tag_name("vertices") {
                return Err(format!(
                    "input VERTEX names '#{target}', which is not this mesh's <vertices>"
                ));
            }
            if !node
                .children()
                .any(|c| c.has_tag_name("input") && c.attribute("semantic") == Some("POSITION"))
            {
                return Err(format!("<vertices id=\"{target}\"> has no POSITION input"));
            }
            // A vertex index picks an item of every input of <vertices>.
            let mut items: Option<u64> = None;
            for inner in node.children().filter(|c| c.has_tag_name("input")) {
                if inner.attribute("semantic") == Some("VERTEX") {
                    return Err(format!("<vertices id=\"{target}\"> has a VERTEX input"));
                }
                if let Some(n) = input_items(inner, mesh, ids)? {
                    items = Some(items.map_or(n, |m| m.min(n)));
                }
            }
            return Ok(items);
        }
        "POSITION" => (*node, 3),
        "NORMAL" | "COLOR" => (*node, 3),
        "TEXCOORD" => (*node, 2),
        _ => return Ok(None),
    };
    if !source.has_tag_name("source") {
        return Err(format!(
            "input {semantic} names <{}>, not a <source>",
            source.tag_name().name()
        ));
    }
    let acc = accessor(source, ids)?;
    if acc.stride < needs || (acc.floats as u64) < needs {
        return Err(format!(
            "input {semantic}: source '{}' has stride {} and {} float parameters; {needs} are needed",
            source.attribute("id").unwrap_or("?"),
            acc.stride,
            acc.floats
        ));
    }
    Ok(Some(acc.count))
}

/// Checks one `<triangles>`, `<polylist>`, … against the sources it indexes.
fn check_primitive(prim: Node, mesh: Node, ids: &HashMap<&str, Node>) -> Result<(), String> {
    let tag = prim.tag_name().name();
    let count = attr_u64(prim, "count", None)?;
    let mut inputs = Vec::new();
    for input in prim.children().filter(|c| c.has_tag_name("input")) {
        let offset = attr_u64(input, "offset", None)?;
        inputs.push((offset, input_items(input, mesh, ids)?));
    }
    let stride = inputs
        .iter()
        .map(|&(o, _)| o.saturating_add(1))
        .max()
        .unwrap_or(1);
    if stride > 64 {
        return Err(format!(
            "<{tag}>: input offset {} is implausible",
            stride - 1
        ));
    }
    let strips = matches!(tag, "tristrips" | "trifans");
    let mut indices = 0u64;
    for p in prim.children().filter(|c| c.has_tag_name("p")) {
        let in_p = p.text().unwrap_or("").split_ascii_whitespace().count() as u64;
        if strips && (!in_p.is_multiple_of(stride) || in_p / stride < 3) {
            return Err(format!(
                "<{tag}><p> of {in_p} indices: a strip or fan needs at least 3 vertices of {stride} indices each"
            ));
        }
        for (k, token) in p.text().unwrap_or("").split_ascii_whitespace().enumerate() {
            let index: u64 = token
                .parse()
                .map_err(|_| format!("<{tag}><p>: '{token}' is not an index"))?;
            let offset = k as u64 % stride;
            for &(o, items) in &inputs {
                if let (true, Some(items)) = (o == offset, items)
                    && index >= items
                {
                    return Err(format!(
                        "<{tag}><p>: index {index} of a source of {items} items"
                    ));
                }
            }
            indices += 1;
        }
    }
    // Every primitive takes at least one index per input: a larger count is a lie
    // (and mesh-loader reserves memory by it).
    if count > indices {
        return Err(format!(
            "<{tag} count=\"{count}\"> but its <p> holds {indices} indices"
        ));
    }
    if let Some(vcount) = child(prim, "vcount") {
        let mut n = 0u64;
        for token in vcount.text().unwrap_or("").split_ascii_whitespace() {
            let _: u64 = token
                .parse()
                .map_err(|_| format!("<{tag}><vcount>: '{token}' is not a count"))?;
            n += 1;
        }
        if n != count {
            return Err(format!(
                "<{tag} count=\"{count}\"> but its <vcount> lists {n} polygons"
            ));
        }
    }
    Ok(())
}

/// Checks COLLADA bytes: nesting, then every mesh's sources, primitives and indices.
pub fn check(bytes: &[u8]) -> Result<(), String> {
    check_depth(bytes, MAX_DEPTH)?;
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("not UTF-8 text (byte {})", e.valid_up_to()))?;
    let doc = Document::parse(text).map_err(|e| format!("malformed XML: {e}"))?;
    let ids: HashMap<&str, Node> = doc
        .descendants()
        .filter_map(|n| n.attribute("id").map(|id| (id, n)))
        .collect();
    for mesh in doc.descendants().filter(|n| n.has_tag_name("mesh")) {
        for source in mesh.children().filter(|c| c.has_tag_name("source")) {
            if child(source, "float_array").is_some() {
                accessor(source, &ids)?;
            }
        }
        for prim in mesh.children().filter(|c| {
            matches!(
                c.tag_name().name(),
                "triangles"
                    | "polylist"
                    | "polygons"
                    | "lines"
                    | "linestrips"
                    | "trifans"
                    | "tristrips"
            )
        }) {
            check_primitive(prim, mesh, &ids)?;
        }
    }
    for instance in doc
        .descendants()
        .filter(|n| n.has_tag_name("instance_geometry") || n.has_tag_name("instance_node"))
    {
        let id = id_ref(instance, "url")?;
        if !ids.contains_key(id) {
            return Err(format!(
                "<{} url=\"#{id}\">: no element has that id",
                instance.tag_name().name()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesting_is_counted_past_comments_and_quotes() {
        let ok = b"<a><!-- <b><c> --><b x='>'/><c></c></a>";
        assert!(check_depth(ok, 2).is_ok());
        assert!(check_depth(ok, 1).is_err());
        let deep = "<a>".repeat(300);
        assert!(check_depth(deep.as_bytes(), MAX_DEPTH).is_err());
    }
}
