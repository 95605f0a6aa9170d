//! The environments, as Python classes: `DoorKey`, `OfficeWorld` and the batched `VecEnv`.
//!
//! Every input from Python is checked before it reaches `srdqn-env`, whose `step` panics on an
//! out-of-range action or a wrong buffer length (programming errors in Rust, bad input here):
//! such input raises `ValueError` instead.

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{
    IntoPyArray, PyArrayDyn, PyReadonlyArray1, PyReadonlyArray3, PyReadwriteArray1,
    PyReadwriteArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use srdqn_env::doorkey::Layout;
use srdqn_env::minigrid::Cell;
use srdqn_env::officeworld::MapSource;
use srdqn_env::{
    ActionSet, Environment, Labelled, Layouts, Observation, OfficeObservation, OfficeTask,
    OfficeWorldConfig, Step,
};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn action_set(name: &str) -> PyResult<ActionSet> {
    match name {
        "minigrid" => Ok(ActionSet::Minigrid),
        "paper" => Ok(ActionSet::Paper),
        _ => Err(PyValueError::new_err(format!(
            "actions {name:?}: expected \"minigrid\" (all seven) or \"paper\" (left, right, forward, pickup, toggle)"
        ))),
    }
}

fn doorkey_observation(name: &str) -> PyResult<Observation> {
    match name {
        "partial" => Ok(Observation::Partial),
        "full" => Ok(Observation::Full),
        _ => Err(PyValueError::new_err(format!(
            "observation {name:?}: expected \"partial\" (the 7x7 view) or \"full\" (the whole grid)"
        ))),
    }
}

fn doorkey_layouts(name: &str) -> PyResult<Layouts> {
    match name {
        "minigrid" => Ok(Layouts::MiniGrid),
        "srdqn" => Ok(Layouts::Srdqn),
        _ => Err(PyValueError::new_err(format!(
            "layouts {name:?}: expected \"minigrid\" (with one key, MiniGrid's layout for the \
             same seed) or \"srdqn\" (this package's generator)"
        ))),
    }
}

fn doorkey_config(
    size: usize,
    n_keys: usize,
    actions: &str,
    observation: &str,
    max_steps: Option<u32>,
    layouts: &str,
) -> PyResult<srdqn_env::DoorKeyConfig> {
    if max_steps == Some(0) {
        return Err(PyValueError::new_err("max_steps must be at least 1"));
    }
    Ok(srdqn_env::DoorKeyConfig {
        size,
        n_keys,
        actions: action_set(actions)?,
        observation: doorkey_observation(observation)?,
        max_steps,
        layouts: doorkey_layouts(layouts)?,
    })
}

fn office_config(
    task: &str,
    map: Option<u64>,
    observation: &str,
    max_steps: u32,
) -> PyResult<OfficeWorldConfig> {
    let names: Vec<&str> = OfficeTask::ALL.iter().map(|t| t.name()).collect();
    let task = OfficeTask::from_name(task).ok_or_else(|| {
        PyValueError::new_err(format!("task {task:?}: expected one of {names:?}"))
    })?;
    let observation = match observation {
        "position_and_flags" => OfficeObservation::PositionAndFlags,
        "position" => OfficeObservation::Position,
        _ => {
            return Err(PyValueError::new_err(format!(
                "observation {observation:?}: expected \"position_and_flags\" or \"position\""
            )));
        }
    };
    if max_steps == 0 {
        return Err(PyValueError::new_err("max_steps must be at least 1"));
    }
    Ok(OfficeWorldConfig {
        task,
        map: map.map_or(MapSource::Paper, MapSource::Random),
        observation,
        max_steps,
    })
}

pub(crate) fn check_action(action: i64, n: usize) -> PyResult<usize> {
    usize::try_from(action)
        .ok()
        .filter(|&a| a < n)
        .ok_or_else(|| PyValueError::new_err(format!("action {action} is not in 0..{n}")))
}

fn cell_tuple(c: Cell) -> (u8, u8, u8) {
    (c.object, c.color, c.state)
}

/// `reset(seed)` into `obs`, as an array.
fn reset_into<'py, E: Environment>(
    py: Python<'py>,
    env: &mut E,
    obs: &mut [u8],
    seed: Option<u64>,
) -> Bound<'py, PyArrayDyn<u8>> {
    env.reset(seed, obs);
    to_array(py, &env.spec().obs_shape, obs)
}

/// `step(action)` into `obs`: `(obs, reward, terminated, truncated)`; an error before the first
/// reset or for an action out of range.
fn step_into<'py, E: Environment>(
    py: Python<'py>,
    env: &mut E,
    obs: &mut [u8],
    started: bool,
    action: i64,
) -> PyResult<(Bound<'py, PyArrayDyn<u8>>, f64, bool, bool)> {
    if !started {
        return Err(PyRuntimeError::new_err("step before the first reset"));
    }
    let action = check_action(action, env.spec().num_actions())?;
    let Step {
        reward,
        terminated,
        truncated,
    } = env.step(action, obs);
    Ok((
        to_array(py, &env.spec().obs_shape, obs),
        reward,
        terminated,
        truncated,
    ))
}

/// A `width × height` grid without the agent, `(width, height, 3)` in MiniGrid's encoding,
/// indexed `[x, y]`.
fn grid_array<'py>(
    py: Python<'py>,
    width: usize,
    height: usize,
    cell: impl Fn(i64, i64) -> Cell,
) -> Bound<'py, PyArrayDyn<u8>> {
    let mut data = Vec::with_capacity(width * height * 3);
    for x in 0..width as i64 {
        for y in 0..height as i64 {
            data.extend_from_slice(&cell(x, y).encode());
        }
    }
    to_array(py, &[width, height, 3], &data)
}

pub(crate) fn to_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: &[u8],
) -> Bound<'py, PyArrayDyn<u8>> {
    // The shape is the spec's and `data` has its length, so this cannot fail.
    ArrayD::from_shape_vec(IxDyn(shape), data.to_vec())
        .unwrap_or_else(|_| ArrayD::zeros(IxDyn(shape)))
        .into_pyarray(py)
}

/// MiniGrid's DoorKey (several keys optional), stepped in Rust.
///
/// Observations are ``uint8`` arrays of :attr:`obs_shape`: ``(7, 7, 3)`` for the partial view
/// (MiniGrid's ``image``), ``(width, height, 3)`` for the full grid (``FullyObsWrapper``).
#[pyclass(module = "srdqn._srdqn")]
pub struct DoorKey {
    env: srdqn_env::DoorKey,
    obs: Vec<u8>,
    started: bool,
}

impl DoorKey {
    fn wrap(env: srdqn_env::DoorKey) -> DoorKey {
        let obs = vec![0; env.spec().obs_len()];
        DoorKey {
            env,
            obs,
            started: false,
        }
    }
}

#[pymethods]
impl DoorKey {
    /// A DoorKey that draws a new layout at every reset: with one key and
    /// ``layouts="minigrid"``, the layout MiniGrid draws for the same seed.
    #[new]
    #[pyo3(signature = (size = 8, n_keys = 1, actions = "minigrid", observation = "partial", max_steps = None, layouts = "minigrid"))]
    fn new(
        size: usize,
        n_keys: usize,
        actions: &str,
        observation: &str,
        max_steps: Option<u32>,
        layouts: &str,
    ) -> PyResult<Self> {
        let config = doorkey_config(size, n_keys, actions, observation, max_steps, layouts)?;
        Ok(DoorKey::wrap(
            srdqn_env::DoorKey::new(config).map_err(value_error)?,
        ))
    }

    /// A DoorKey that starts every episode from an explicit world.
    ///
    /// ``grid`` is a ``(width, height, 3)`` ``uint8`` array in MiniGrid's encoding, indexed
    /// ``[x, y]`` (what ``minigrid``'s ``env.grid.encode()`` returns); the agent is not in it.
    #[staticmethod]
    #[pyo3(signature = (grid, agent_pos, agent_dir, carrying = None, actions = "minigrid", observation = "partial", max_steps = None))]
    fn from_layout(
        grid: PyReadonlyArray3<'_, u8>,
        agent_pos: (usize, usize),
        agent_dir: u8,
        carrying: Option<(u8, u8, u8)>,
        actions: &str,
        observation: &str,
        max_steps: Option<u32>,
    ) -> PyResult<Self> {
        let grid = grid.as_array();
        let shape = grid.shape();
        if shape[2] != 3 {
            return Err(PyValueError::new_err(format!(
                "grid has shape {shape:?}: expected (width, height, 3)"
            )));
        }
        let (width, height) = (shape[0], shape[1]);
        let mut cells = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                cells.push(Cell::new(grid[[x, y, 0]], grid[[x, y, 1]], grid[[x, y, 2]]));
            }
        }
        let layout = Layout {
            width,
            height,
            cells,
            agent_pos,
            agent_dir,
            carrying: carrying.map(|(o, c, s)| Cell::new(o, c, s)),
        };
        // A fixed world draws nothing: the generator does not matter.
        let config = doorkey_config(width, 1, actions, observation, max_steps, "minigrid")?;
        Ok(DoorKey::wrap(
            srdqn_env::DoorKey::from_layout(config, layout).map_err(value_error)?,
        ))
    }

    /// Starts an episode and returns its first observation. ``seed`` reseeds the generator;
    /// ``None`` continues its stream.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArrayDyn<u8>> {
        self.started = true;
        reset_into(py, &mut self.env, &mut self.obs, seed)
    }

    /// Applies an action id; returns ``(obs, reward, terminated, truncated)``.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArrayDyn<u8>>, f64, bool, bool)> {
        step_into(py, &mut self.env, &mut self.obs, self.started, action)
    }

    /// The world as text (``##`` wall, ``G`` goal, ``K``/``D`` key/door with a colour letter,
    /// the agent as an arrow), then what the agent carries.
    fn render(&self) -> String {
        self.env.render()
    }

    /// The grid without the agent, ``(width, height, 3)`` in MiniGrid's encoding, ``[x, y]``.
    fn grid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<u8>> {
        grid_array(py, self.env.width(), self.env.height(), |x, y| {
            self.env.cell(x, y)
        })
    }

    /// The agent's ``(x, y)``, x right, y down.
    #[getter]
    fn agent_pos(&self) -> (usize, usize) {
        self.env.agent_pos()
    }

    /// The agent's heading: 0 = +x, 1 = +y, 2 = -x, 3 = -y (MiniGrid's ``agent_dir``).
    #[getter]
    fn agent_dir(&self) -> u8 {
        self.env.agent_dir()
    }

    /// The carried object as ``(object, colour, state)`` codes, or ``None``.
    #[getter]
    fn carrying(&self) -> Option<(u8, u8, u8)> {
        self.env.carrying().map(cell_tuple)
    }

    /// Steps taken in this episode.
    #[getter]
    fn step_count(&self) -> u32 {
        self.env.step_count()
    }

    /// The step limit (MiniGrid's ``10 * size**2`` by default).
    #[getter]
    fn max_steps(&self) -> u32 {
        self.env.max_steps()
    }

    /// Grid width, walls included.
    #[getter]
    fn width(&self) -> usize {
        self.env.width()
    }

    /// Grid height, walls included.
    #[getter]
    fn height(&self) -> usize {
        self.env.height()
    }

    /// Shape of one observation.
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.env.spec().obs_shape.clone()
    }

    /// One name per action id.
    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        self.env.spec().action_names.clone()
    }

    /// A short name, e.g. ``DoorKey-8x8`` or ``DoorKey-8x8-2keys``.
    #[getter]
    fn name(&self) -> String {
        self.env.spec().name.clone()
    }

    /// The reward-machine propositions true now, as a bit set (bit i = letter 'a' + i).
    #[getter]
    fn labels(&self) -> u32 {
        self.env.labels()
    }
}

/// One of MiniGrid's key/door/box/ball tasks (``MiniGrid-Unlock-v0``, the six
/// ``MiniGrid-KeyCorridor…-v0``, …), stepped in Rust: layouts equal MiniGrid's for the same
/// seed, steps equal MiniGrid's.
///
/// Observations are MiniGrid's ``image``: ``uint8`` arrays of shape ``(7, 7, 3)``.
#[pyclass(module = "srdqn._srdqn")]
pub struct MiniGridFamily {
    env: srdqn_env::FamilyEnv,
    obs: Vec<u8>,
    started: bool,
}

#[pymethods]
impl MiniGridFamily {
    /// The environment of MiniGrid id ``env_id`` with ``actions`` ``"minigrid"`` (seven) or
    /// ``"paper"`` (left, right, forward, pickup, toggle).
    #[new]
    #[pyo3(signature = (env_id, actions = "minigrid"))]
    fn new(env_id: &str, actions: &str) -> PyResult<Self> {
        let env =
            srdqn_env::FamilyEnv::from_name(env_id, action_set(actions)?).map_err(value_error)?;
        let obs = vec![0; env.spec().obs_len()];
        Ok(MiniGridFamily {
            env,
            obs,
            started: false,
        })
    }

    /// The ids this class runs, in MiniGrid's names.
    #[staticmethod]
    fn ids() -> Vec<&'static str> {
        srdqn_env::MiniGridId::ALL
            .iter()
            .map(|id| id.name())
            .collect()
    }

    /// Starts an episode and returns its first observation. ``seed`` reseeds the generator
    /// (as Gymnasium's ``reset(seed=...)``); ``None`` continues its stream.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArrayDyn<u8>> {
        self.started = true;
        reset_into(py, &mut self.env, &mut self.obs, seed)
    }

    /// Applies an action id; returns ``(obs, reward, terminated, truncated)``.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArrayDyn<u8>>, f64, bool, bool)> {
        step_into(py, &mut self.env, &mut self.obs, self.started, action)
    }

    /// The world as text, then the mission and what the agent carries.
    fn render(&self) -> String {
        self.env.render()
    }

    /// The grid without the agent, ``(width, height, 3)`` in MiniGrid's encoding, ``[x, y]``.
    fn grid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<u8>> {
        grid_array(py, self.env.width(), self.env.height(), |x, y| {
            self.env.cell(x, y)
        })
    }

    /// MiniGrid's mission string, e.g. ``"pick up the blue ball"``.
    #[getter]
    fn mission(&self) -> &'static str {
        self.env.mission().text()
    }

    /// The agent's ``(x, y)``, x right, y down.
    #[getter]
    fn agent_pos(&self) -> (usize, usize) {
        self.env.agent_pos()
    }

    /// The agent's heading: 0 = +x, 1 = +y, 2 = -x, 3 = -y (MiniGrid's ``agent_dir``).
    #[getter]
    fn agent_dir(&self) -> u8 {
        self.env.agent_dir()
    }

    /// The carried object as ``(object, colour, state)`` codes, or ``None``.
    #[getter]
    fn carrying(&self) -> Option<(u8, u8, u8)> {
        self.env.carrying().map(cell_tuple)
    }

    /// ``(x, y)`` of the object whose pickup (or, in Unlock, whose opening) ends the
    /// episode, while it lies on the grid.
    #[getter]
    fn target_pos(&self) -> Option<(usize, usize)> {
        self.env.target_pos()
    }

    /// Steps taken in this episode.
    #[getter]
    fn step_count(&self) -> u32 {
        self.env.step_count()
    }

    /// The step limit (MiniGrid's for the id).
    #[getter]
    fn max_steps(&self) -> u32 {
        self.env.max_steps()
    }

    /// Grid width, walls included.
    #[getter]
    fn width(&self) -> usize {
        self.env.width()
    }

    /// Grid height, walls included.
    #[getter]
    fn height(&self) -> usize {
        self.env.height()
    }

    /// Shape of one observation.
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.env.spec().obs_shape.clone()
    }

    /// One name per action id.
    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        self.env.spec().action_names.clone()
    }

    /// The MiniGrid id.
    #[getter]
    fn name(&self) -> &'static str {
        self.env.id().name()
    }
}

/// OfficeWorld (Toro Icarte et al.; ISA's variant), stepped in Rust.
///
/// Observations are ``uint8`` arrays: a one-hot of the agent's cell (index ``y*12 + x``, 108
/// entries) then, by default, six flags (coffee, mail, visited A, B, C, D).
#[pyclass(module = "srdqn._srdqn")]
pub struct OfficeWorld {
    env: srdqn_env::OfficeWorld,
    obs: Vec<u8>,
    started: bool,
}

#[pymethods]
impl OfficeWorld {
    /// ``map=None`` is the paper's map; an int draws a random map with ISA's rules from it.
    #[new]
    #[pyo3(signature = (task = "DeliverCoffee", map = None, observation = "position_and_flags", max_steps = 250))]
    fn new(task: &str, map: Option<u64>, observation: &str, max_steps: u32) -> PyResult<Self> {
        let config = office_config(task, map, observation, max_steps)?;
        let env = srdqn_env::OfficeWorld::new(config).map_err(value_error)?;
        let obs = vec![0; env.spec().obs_len()];
        Ok(OfficeWorld {
            env,
            obs,
            started: false,
        })
    }

    /// Starts an episode (the map is fixed: the seed changes nothing) and returns the first
    /// observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArrayDyn<u8>> {
        self.started = true;
        reset_into(py, &mut self.env, &mut self.obs, seed)
    }

    /// Applies an action id (0 up, 1 right, 2 down, 3 left); returns
    /// ``(obs, reward, terminated, truncated)``.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArrayDyn<u8>>, f64, bool, bool)> {
        if !self.started {
            return Err(PyRuntimeError::new_err("step before the first reset"));
        }
        let action = check_action(action, self.env.spec().num_actions())?;
        let s = self.env.step(action, &mut self.obs);
        let obs = to_array(py, &self.env.spec().obs_shape, &self.obs);
        Ok((obs, s.reward, s.terminated, s.truncated))
    }

    /// The map as text, top row first (``@`` agent, ``A``-``D`` rooms, ``f`` coffee, ``m``
    /// mail, ``g`` office, ``n`` decoration), then the flags.
    fn render(&self) -> String {
        self.env.render()
    }

    /// The agent's ``(x, y)``, y upwards.
    #[getter]
    fn agent_pos(&self) -> (usize, usize) {
        self.env.agent_pos()
    }

    /// Whether the agent has a coffee.
    #[getter]
    fn has_coffee(&self) -> bool {
        self.env.has_coffee()
    }

    /// Whether the agent has the mail.
    #[getter]
    fn has_mail(&self) -> bool {
        self.env.has_mail()
    }

    /// The room flags A, B, C, D.
    #[getter]
    fn visited(&self) -> [bool; 4] {
        self.env.visited()
    }

    /// Steps taken in this episode.
    #[getter]
    fn step_count(&self) -> u32 {
        self.env.step_count()
    }

    /// The task's name.
    #[getter]
    fn task(&self) -> &'static str {
        self.env.task().name()
    }

    /// Shape of one observation.
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.env.spec().obs_shape.clone()
    }

    /// One name per action id.
    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        self.env.spec().action_names.clone()
    }

    /// A short name, e.g. ``OfficeWorld-DeliverCoffee``.
    #[getter]
    fn name(&self) -> String {
        self.env.spec().name.clone()
    }

    /// The map: a dict of ``agent``, ``coffees``, ``mail``, ``office``, ``rooms`` (A-D),
    /// ``decorations``, as ``(x, y)`` cells.
    #[allow(clippy::type_complexity)]
    fn map_cells(
        &self,
    ) -> (
        (usize, usize),
        Vec<(usize, usize)>,
        (usize, usize),
        (usize, usize),
        [(usize, usize); 4],
        Vec<(usize, usize)>,
    ) {
        let m = self.env.map();
        (
            m.agent,
            m.coffees.clone(),
            m.mail,
            m.office,
            m.rooms,
            m.decorations.clone(),
        )
    }

    /// Whether moving with ``action`` from cell ``(x, y)`` is stopped by a wall or the edge.
    fn blocked(&self, x: usize, y: usize, action: i64) -> PyResult<bool> {
        use srdqn_env::officeworld::{HEIGHT, WIDTH};
        if x >= WIDTH || y >= HEIGHT {
            return Err(PyValueError::new_err(format!(
                "cell ({x}, {y}) is outside the {WIDTH}x{HEIGHT} map"
            )));
        }
        let action = check_action(action, 4)?;
        Ok(srdqn_env::officeworld::blocked((x, y), action))
    }

    /// The reward-machine propositions true now, as a bit set (bit i = letter 'a' + i).
    #[getter]
    fn labels(&self) -> u32 {
        self.env.labels()
    }
}

/// What a [`VecEnv`] reports per environment besides the observation: the agent's heading
/// (DoorKey's `direction`; 0 where there is none).
trait Heading {
    fn heading(&self) -> i64;
}

impl Heading for srdqn_env::DoorKey {
    fn heading(&self) -> i64 {
        self.agent_dir() as i64
    }
}

impl Heading for srdqn_env::OfficeWorld {
    fn heading(&self) -> i64 {
        0
    }
}

/// The environments of a [`VecEnv`], all of one kind.
enum Envs {
    DoorKey(Vec<srdqn_env::DoorKey>),
    Office(Vec<srdqn_env::OfficeWorld>),
}

/// The output arrays of one batched call, checked against the number of environments.
struct Out<'a> {
    obs: &'a mut [u8],
    obs_len: usize,
    rewards: &'a mut [f64],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    direction: Option<&'a mut [i64]>,
}

fn reset_all<E: Environment + Heading>(envs: &mut [E], seeds: &[Option<u64>], out: &mut Out<'_>) {
    let len = out.obs_len;
    for (i, (env, seed)) in envs.iter_mut().zip(seeds).enumerate() {
        env.reset(*seed, &mut out.obs[i * len..(i + 1) * len]);
        if let Some(d) = out.direction.as_mut() {
            d[i] = env.heading();
        }
    }
}

fn step_all<E: Environment + Heading>(
    envs: &mut [E],
    needs_reset: &mut [bool],
    actions: &[i64],
    out: &mut Out<'_>,
) {
    let len = out.obs_len;
    for (i, env) in envs.iter_mut().enumerate() {
        let obs = &mut out.obs[i * len..(i + 1) * len];
        if needs_reset[i] {
            env.reset(None, obs);
            out.rewards[i] = 0.0;
            out.terminated[i] = false;
            out.truncated[i] = false;
            needs_reset[i] = false;
        } else {
            // In range: every action was checked against the action count before.
            let s = env.step(actions[i] as usize, obs);
            out.rewards[i] = s.reward;
            out.terminated[i] = s.terminated;
            out.truncated[i] = s.truncated;
            needs_reset[i] = s.done();
        }
        if let Some(d) = out.direction.as_mut() {
            d[i] = env.heading();
        }
    }
}

/// N environments of one configuration, stepped in one call into arrays the caller owns.
///
/// Autoreset is Gymnasium's *next-step* mode: the step that ends an episode returns its last
/// observation; the following :meth:`step` resets that environment instead of stepping it
/// (its action is ignored) and reports reward 0, not terminated, not truncated.
#[pyclass(module = "srdqn._srdqn")]
pub struct VecEnv {
    envs: Envs,
    num_envs: usize,
    obs_shape: Vec<usize>,
    obs_len: usize,
    num_actions: usize,
    needs_reset: Vec<bool>,
    started: bool,
}

impl VecEnv {
    fn build(envs: Envs) -> PyResult<VecEnv> {
        let (spec, n) = match &envs {
            Envs::DoorKey(e) => (e.first().map(|e| e.spec().clone()), e.len()),
            Envs::Office(e) => (e.first().map(|e| e.spec().clone()), e.len()),
        };
        let Some(spec) = spec else {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        };
        Ok(VecEnv {
            envs,
            num_envs: n,
            obs_len: spec.obs_len(),
            num_actions: spec.num_actions(),
            obs_shape: spec.obs_shape,
            needs_reset: vec![false; n],
            started: false,
        })
    }

    fn check_len(&self, what: &str, len: usize) -> PyResult<()> {
        if len != self.num_envs {
            return Err(PyValueError::new_err(format!(
                "{what} has {len} entries, expected num_envs = {}",
                self.num_envs
            )));
        }
        Ok(())
    }

    fn obs_slice<'a>(&self, obs: &'a mut PyReadwriteArrayDyn<'_, u8>) -> PyResult<&'a mut [u8]> {
        let mut expected = vec![self.num_envs];
        expected.extend_from_slice(&self.obs_shape);
        if obs.shape() != expected.as_slice() {
            return Err(PyValueError::new_err(format!(
                "obs has shape {:?}, expected {expected:?}",
                obs.shape()
            )));
        }
        obs.as_slice_mut()
            .map_err(|_| PyValueError::new_err("obs must be a C-contiguous uint8 array"))
    }

    fn direction<'a>(
        &self,
        direction: &'a mut Option<PyReadwriteArray1<'_, i64>>,
    ) -> PyResult<Option<&'a mut [i64]>> {
        match direction.as_mut() {
            Some(d) => {
                let d = slice_mut(d, "direction")?;
                self.check_len("direction", d.len())?;
                Ok(Some(d))
            }
            None => Ok(None),
        }
    }
}

fn slice_mut<'a, T: numpy::Element>(
    a: &'a mut PyReadwriteArray1<'_, T>,
    what: &str,
) -> PyResult<&'a mut [T]> {
    a.as_slice_mut()
        .map_err(|_| PyValueError::new_err(format!("{what} must be a contiguous array")))
}

#[pymethods]
impl VecEnv {
    /// ``num_envs`` DoorKeys (same arguments as :class:`DoorKey`).
    #[staticmethod]
    #[pyo3(signature = (num_envs, size = 8, n_keys = 1, actions = "minigrid", observation = "partial", max_steps = None, layouts = "minigrid"))]
    fn doorkey(
        num_envs: usize,
        size: usize,
        n_keys: usize,
        actions: &str,
        observation: &str,
        max_steps: Option<u32>,
        layouts: &str,
    ) -> PyResult<Self> {
        let config = doorkey_config(size, n_keys, actions, observation, max_steps, layouts)?;
        let envs = (0..num_envs)
            .map(|_| srdqn_env::DoorKey::new(config.clone()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(value_error)?;
        VecEnv::build(Envs::DoorKey(envs))
    }

    /// ``num_envs`` OfficeWorlds (same arguments as :class:`OfficeWorld`).
    #[staticmethod]
    #[pyo3(signature = (num_envs, task = "DeliverCoffee", map = None, observation = "position_and_flags", max_steps = 250))]
    fn officeworld(
        num_envs: usize,
        task: &str,
        map: Option<u64>,
        observation: &str,
        max_steps: u32,
    ) -> PyResult<Self> {
        let config = office_config(task, map, observation, max_steps)?;
        let envs = (0..num_envs)
            .map(|_| srdqn_env::OfficeWorld::new(config.clone()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(value_error)?;
        VecEnv::build(Envs::Office(envs))
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Shape of one environment's observation.
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.obs_shape.clone()
    }

    /// Number of actions.
    #[getter]
    fn num_actions(&self) -> usize {
        self.num_actions
    }

    /// Resets every environment: environment i with ``seeds[i]`` (``None`` continues its
    /// stream), writing observations into ``obs`` (``(num_envs, *obs_shape)`` uint8) and
    /// headings into ``direction`` if given.
    #[pyo3(signature = (seeds, obs, direction = None))]
    fn reset(
        &mut self,
        seeds: Vec<Option<u64>>,
        mut obs: PyReadwriteArrayDyn<'_, u8>,
        mut direction: Option<PyReadwriteArray1<'_, i64>>,
    ) -> PyResult<()> {
        self.check_len("seeds", seeds.len())?;
        let mut out = Out {
            obs_len: self.obs_len,
            obs: self.obs_slice(&mut obs)?,
            rewards: &mut [],
            terminated: &mut [],
            truncated: &mut [],
            direction: self.direction(&mut direction)?,
        };
        match &mut self.envs {
            Envs::DoorKey(e) => reset_all(e, &seeds, &mut out),
            Envs::Office(e) => reset_all(e, &seeds, &mut out),
        }
        self.needs_reset.fill(false);
        self.started = true;
        Ok(())
    }

    /// Steps every environment with ``actions[i]`` (int64), autoresetting those whose episode
    /// ended at the previous call, and writes into the given arrays.
    #[pyo3(signature = (actions, obs, rewards, terminated, truncated, direction = None))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        actions: PyReadonlyArray1<'_, i64>,
        mut obs: PyReadwriteArrayDyn<'_, u8>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut direction: Option<PyReadwriteArray1<'_, i64>>,
    ) -> PyResult<()> {
        if !self.started {
            return Err(PyRuntimeError::new_err("step before the first reset"));
        }
        let actions = actions
            .as_slice()
            .map_err(|_| PyValueError::new_err("actions must be a contiguous int64 array"))?;
        self.check_len("actions", actions.len())?;
        for &a in actions.iter() {
            check_action(a, self.num_actions)?;
        }
        let mut out = Out {
            obs_len: self.obs_len,
            obs: self.obs_slice(&mut obs)?,
            rewards: slice_mut(&mut rewards, "rewards")?,
            terminated: slice_mut(&mut terminated, "terminated")?,
            truncated: slice_mut(&mut truncated, "truncated")?,
            direction: self.direction(&mut direction)?,
        };
        for (what, n) in [
            ("rewards", out.rewards.len()),
            ("terminated", out.terminated.len()),
            ("truncated", out.truncated.len()),
        ] {
            self.check_len(what, n)?;
        }
        match &mut self.envs {
            Envs::DoorKey(e) => step_all(e, &mut self.needs_reset, actions, &mut out),
            Envs::Office(e) => step_all(e, &mut self.needs_reset, actions, &mut out),
        }
        Ok(())
    }
}
