//! MATLAB: a script whose numeric part (`M`, the blocks, the map from
//! physical values to the normalised deltas and the closed-form evaluation
//! of `A, B, C, D`) is plain MATLAB that Octave also runs, and whose second
//! part, when the Robust Control Toolbox is there, builds one normalised
//! `ureal` per block (`<name>_delta`, nominal 0, range [-1, 1]) and the
//! uncertain model `sys = lft(Delta, H)`.
//!
//! MATLAB's `lft(Delta, H)` with `Delta` the smaller system is the upper
//! LFT: the outputs of `Delta` feed the *first* inputs of `H` and the
//! *first* outputs of `H` feed `Delta`. `H` is therefore `M` with its
//! uncertainty channels moved first: inputs `[w; u]`, outputs `[z; y]`.
//! Functions cannot be defined in a script that both MATLAB (local
//! functions at the end only) and Octave (definitions before use only)
//! accept, so the functions are anonymous.

use nalgebra::DMatrix;

use super::{rows, ExportModel, Syntax};

struct Matlab;

impl Syntax for Matlab {
    fn string(&self, s: &str) -> String {
        // Single-quoted char arrays: a quote doubles; a line break cannot
        // appear in a literal.
        let text: String = s
            .chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect();
        format!("'{}'", text.replace('\'', "''"))
    }
    fn list(&self, items: &[String]) -> String {
        format!("{{{}}}", items.join(", "))
    }
    fn records(&self, fields: &[&str], rows: &[Vec<String>]) -> String {
        if rows.is_empty() {
            // An empty struct array that still has the fields.
            let empty: Vec<String> = fields.iter().map(|f| format!("'{f}', {{}}")).collect();
            return format!("struct({})", empty.join(", "));
        }
        let items: Vec<String> = rows
            .iter()
            .map(|row| {
                let pairs: Vec<String> = fields
                    .iter()
                    .zip(row)
                    .map(|(k, v)| format!("'{k}', {v}"))
                    .collect();
                format!("  struct({})", pairs.join(", "))
            })
            .collect();
        format!("[ ...\n{} ...\n]", items.join(", ...\n"))
    }
    fn matrix(&self, m: &DMatrix<f64>) -> String {
        if m.nrows() == 0 || m.ncols() == 0 {
            return format!("zeros({}, {})", m.nrows(), m.ncols());
        }
        format!("[\n{}\n]", rows(self, m, " ").join(";\n"))
    }
}

const HEADER: &str = "\
% Model {NAME} exported by sdt: a linear model that depends on parameters.
%
% The model is the upper LFT
%   [xd; y; z] = M [x; u; w],   w = Delta z,
%   Delta = blkdiag(delta_1 * eye(r_1), ..., delta_k * eye(r_k))  (one block per entry of blocks),
% with the normalised delta = (v - center) / half_width in [-1, 1], where v is
% the parameter's physical value, or tan(value / 4) for an angle (radians).
% M has rows [xd; y; z] (nx, ny, nz of them) and columns [x; u; w] (nx, nu, nz).
%
% Numeric part (MATLAB or Octave, no toolbox):
%   d = to_delta(p)   p: physical values, one per block in the order of
%                     blocks (SI, rad); nominal_values gives the nominal ones
%   T = evaluate(p)   T.A, T.B, T.C, T.D at p, by the closed formula
%                     [A B; C D] = M11 + M12 D (I - M22 D)^-1 M21, D = Delta
%   H_A, H_B, H_C, H_D  M with the uncertainty channels first: inputs
%                     [w; u], outputs [z; y], as lft(Delta, H) takes it
% Uncertain part (MATLAB with the Robust Control Toolbox): one ureal
% <name>_delta per block, nominal 0, range [-1, 1], and sys = lft(Delta, H),
% an uss; go on with wcgain, musyn or hinfstruct.
";

const NUMERIC: &str = "
% Block data as row vectors (1 x 0 without blocks); the parameters of the
% blocks come first in params.
nb = numel(blocks);
row = @(v) reshape(v, 1, []);
occurrences = row([blocks.occurrences]);
nominal_values = row([blocks.nominal]);
is_angle = logical(row([blocks.angle]));
center = row([blocks.center]);
half_width = row([blocks.half_width]);
lo = row([params(1:nb).lo]);
hi = row([params(1:nb).hi]);
block_names = {blocks.name};

% The LFT variable of each block: the value, or tan(value / 4) for an angle.
lft_variable = @(p) row(p) .* ~is_angle + tan(row(p) / 4) .* is_angle;
% Values outside [lo, hi] (by more than 1e-12 of the width) are refused.
sdt_ok = @(p) isfinite(row(p)) & row(p) >= lo - 1e-12 * (hi - lo) & row(p) <= hi + 1e-12 * (hi - lo);
in_range = @(p) numel(p) == nb && all(sdt_ok(p));
sdt_choose = @(k, varargin) varargin{k}();
sdt_refuse = @(p) sdt_choose(1 + (numel(p) == nb), ...
  @() error('sdt:count', 'expected %d physical values (%s), got %d', nb, strjoin(block_names, ', '), numel(p)), ...
  @() error('sdt:range', 'outside the parameter range [lo, hi]: %s', strjoin(block_names(~sdt_ok(p)), ', ')));
to_delta = @(p) sdt_choose(1 + in_range(p), @() sdt_refuse(p), ...
  @() max(-1, min(1, (lft_variable(min(max(row(p), lo), hi)) - center) ./ half_width)));

% [A B; C D] at the normalised deltas d (one per block).
% block_index(i): the block of uncertainty channel i (repelem refuses empty input).
block_index = zeros(1, 0);
for k = 1:nb
  block_index = [block_index, k * ones(1, occurrences(k))];
end
sdt_D = @(d) diag(d(block_index));
M11 = M(1:nx+ny, 1:nx+nu);
M12 = M(1:nx+ny, nx+nu+1:end);
M21 = M(nx+ny+1:end, 1:nx+nu);
M22 = M(nx+ny+1:end, nx+nu+1:end);
closed = @(d) M11 + M12 * sdt_D(d) * ((eye(nz) - M22 * sdt_D(d)) \\ M21);
sdt_split = @(T) struct('A', T(1:nx, 1:nx), 'B', T(1:nx, nx+1:end), ...
  'C', T(nx+1:end, 1:nx), 'D', T(nx+1:end, nx+1:end));
evaluate = @(p) sdt_split(closed(to_delta(p)));

% H: M with the uncertainty channels first (inputs [w; u], outputs [z; y]),
% as lft(Delta, H) wants it: MATLAB closes Delta on the first channels of
% H, the upper LFT.
xs = 1:nx; us = nx+1:nx+nu; ws = nx+nu+1:nx+nu+nz;
ys = nx+1:nx+ny; zs = nx+ny+1:nx+ny+nz;
H_A = M(xs, xs);
H_B = [M(xs, ws), M(xs, us)];
H_C = [M(zs, xs); M(ys, xs)];
H_D = [M(zs, ws), M(zs, us); M(ys, ws), M(ys, us)];
";

const UNCERTAIN: &str = "
% Uncertain model (Robust Control Toolbox; Octave has no ureal).
if exist('ureal') > 0 && exist('OCTAVE_VERSION', 'builtin') == 0
  H = ss(H_A, H_B, H_C, H_D);
  H.InputName = [repmat({''}, nz, 1); inputs(:)];
  H.OutputName = [repmat({''}, nz, 1); outputs(:)];
  if nx > 0
    H.StateName = states(:);
  end
";

/// A MATLAB identifier for the `ureal` of parameter `name`.
fn variable(name: &str) -> String {
    if name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        format!("{name}_delta")
    } else {
        format!("p{name}_delta")
    }
}

/// The script text.
pub(super) fn write(e: &ExportModel) -> String {
    let l = e.literals(&Matlab);
    let mut out = HEADER.replace("{NAME}", &e.name);
    out.push_str(&format!("\nname = {};\n", l.name));
    out.push_str(&format!(
        "nx = {}; nu = {}; ny = {}; nz = {};\n",
        l.nx, l.nu, l.ny, l.nz
    ));
    out.push_str(&format!("inputs = {};\n", l.inputs));
    out.push_str(&format!("outputs = {};\n", l.outputs));
    out.push_str(&format!("states = {};\n", l.states));
    out.push_str("% Parameters (physical units): those of the blocks first, in block order.\n");
    out.push_str(&format!("params = {};\n", l.params));
    out.push_str("% Delta blocks, in the order of the w, z channels (as `sdt lft --json`).\n");
    out.push_str(&format!("blocks = {};\n", l.blocks));
    out.push_str("% M: rows [xd; y; z], columns [x; u; w].\n");
    out.push_str(&format!("M = {};\n", l.m));
    out.push_str(NUMERIC);
    out.push_str(UNCERTAIN);
    let ureal: Vec<String> = e
        .blocks
        .iter()
        .map(|b| {
            let v = variable(b.parameter.name());
            format!("  {v} = ureal('{v}', 0, 'Range', [-1, 1]);\n")
        })
        .collect();
    out.push_str(&ureal.concat());
    if e.blocks.is_empty() {
        out.push_str("  sys = uss(H);\n");
    } else {
        let parts: Vec<String> = e
            .blocks
            .iter()
            .map(|b| format!("{} * eye({})", variable(b.parameter.name()), b.occurrences))
            .collect();
        out.push_str(&format!("  Delta = blkdiag({});\n", parts.join(", ")));
        out.push_str("  sys = lft(Delta, H);\n");
    }
    out.push_str("end\n");
    out
}
