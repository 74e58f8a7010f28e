//! JSON: what `sdt lft --json` gives (`m`, `blocks`, `nx`, `nu`, `ny`,
//! `nz`), plus `name`, `inputs`, `outputs`, `states` and `params`
//! (`{name, nominal, lo, hi, angle}`, the block parameters first).

use nalgebra::DMatrix;

use super::{quoted, rows, ExportModel, Syntax};

struct Json;

impl Syntax for Json {
    fn string(&self, s: &str) -> String {
        quoted(s, &[])
    }
    fn list(&self, items: &[String]) -> String {
        format!("[{}]", items.join(", "))
    }
    fn records(&self, fields: &[&str], rows: &[Vec<String>]) -> String {
        let items: Vec<String> = rows
            .iter()
            .map(|row| {
                let pairs: Vec<String> = fields
                    .iter()
                    .zip(row)
                    .map(|(k, v)| format!("{}: {v}", self.string(k)))
                    .collect();
                format!("{{{}}}", pairs.join(", "))
            })
            .collect();
        if items.is_empty() {
            "[]".into()
        } else {
            format!("[\n    {}\n  ]", items.join(",\n    "))
        }
    }
    fn matrix(&self, m: &DMatrix<f64>) -> String {
        let r: Vec<String> = rows(self, m, ", ")
            .into_iter()
            .map(|r| format!("[{r}]"))
            .collect();
        if r.is_empty() {
            "[]".into()
        } else {
            format!("[\n    {}\n  ]", r.join(",\n    "))
        }
    }
}

/// The JSON object, one key per line.
pub(super) fn write(e: &ExportModel) -> String {
    let l = e.literals(&Json);
    let pairs = [
        ("name", l.name),
        ("nx", l.nx),
        ("nu", l.nu),
        ("ny", l.ny),
        ("nz", l.nz),
        ("inputs", l.inputs),
        ("outputs", l.outputs),
        ("states", l.states),
        ("params", l.params),
        ("blocks", l.blocks),
        ("m", l.m),
    ];
    let body: Vec<String> = pairs
        .iter()
        .map(|(k, v)| format!("  \"{k}\": {v}"))
        .collect();
    format!("{{\n{}\n}}\n", body.join(",\n"))
}

#[cfg(test)]
mod tests {
    use super::super::tests::small;
    use super::super::{ExportModel, Target};

    #[test]
    fn the_json_parses_and_gives_m_and_the_blocks_back() {
        let (lft, params) = small();
        let e = ExportModel::new("small", &lft, &params).unwrap();
        let v: serde_json::Value = serde_json::from_str(&e.write(Target::Json)).unwrap();
        let m = lft.m();
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                assert_eq!(v["m"][i][j].as_f64().unwrap(), m[(i, j)]);
            }
        }
        let theta = &v["blocks"][1];
        assert_eq!(theta["name"], "theta");
        assert_eq!(theta["angle"], true);
        assert_eq!(theta["occurrences"], 1);
        // center and half-width of tan(theta / 4) over [-1, 2] rad.
        let (a, b) = ((-0.25f64).tan(), 0.5f64.tan());
        assert_eq!(theta["center"].as_f64().unwrap(), 0.5 * (a + b));
        assert_eq!(theta["half_width"].as_f64().unwrap(), 0.5 * (b - a));
        assert_eq!(v["inputs"][1], "u\"2");
        assert_eq!(v["params"][2]["name"], "k");
        assert_eq!(v["nz"], 2);
    }
}
