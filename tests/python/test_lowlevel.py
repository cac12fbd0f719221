"""lowlevel.py against capi/tetherplan.h and the loaded library.

* every C function of the header is declared, with the header's number of parameters, its
  handle parameters typed by their handle class and its return type;
* handles: an argument of another handle type (the arguments of ``simulate(path, scene)``
  swapped, say) or of no handle type raises TypeError naming the function, the argument, the
  expected and the given type, and a closed handle ValueError, for every handle parameter of
  every function, before C is called; the handle base class on its own;
* every struct of the header has a ctypes mirror with its fields in order, and the sizes and
  offsets the library reports (``tp_struct_layout``);
* the version: the library's is the package's, and a mismatch fails the import;
* the enum names (STATE_RULES, PLAN_STATUSES) come from the library in the header's order;
  the enums and option versions lowlevel mirrors are the header's.
"""

import ctypes
import gc
import os
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

import tetherplan as tp
from tetherplan import lowlevel as ll
from tetherplan.scene import PLAN_STATUSES, STATE_RULES

ROOT = pathlib.Path(__file__).resolve().parents[2]
HEADER = ROOT / "capi" / "tetherplan.h"
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"
HANDLE_TYPES = (ll.TpScene, ll.TpPath, ll.TpTrajectory, ll.TpSync, ll.TpMpc, ll.TpFlight,
                ll.TpCancel)

# ---- the header, parsed ------------------------------------------------------------------------


def _header_text() -> str:
    """capi/tetherplan.h without comments and preprocessor lines."""
    text = re.sub(r"/\*.*?\*/", " ", HEADER.read_text(), flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r"^\s*#[^\n]*", " ", text, flags=re.M)


def header_structs() -> dict:
    """``{"tp_catenary": ["a", "b", ...], ...}``: every struct the header defines, its fields in
    order (``double a, b[3];`` declares a and b)."""
    structs = {}
    for name, body, alias in re.findall(r"typedef\s+struct\s+(\w+)\s*\{(.*?)\}\s*(\w+)\s*;",
                                        _header_text(), flags=re.S):
        assert name == alias, f"typedef struct {name} {{...}} {alias}"
        fields = []
        for declaration in filter(str.strip, body.split(";")):
            for declarator in declaration.split(","):
                fields.append(re.findall(r"(\w+)\s*(?:\[[^\]]*\]\s*)*$", declarator.strip())[0])
        structs[name] = fields
    return structs


def header_functions() -> dict:
    """``{"tp_scene_check": ("int", ["const tp_scene* scene", ...]), ...}``."""
    functions = {}
    text = re.sub(r"\s+", " ", _header_text())
    for result, name, params in re.findall(r"TP_API ([^;()]*?)\s*\b(tp_\w+)\s*\(([^()]*)\)\s*;",
                                           text):
        params = [p.strip() for p in params.split(",")]
        functions[name] = (result.replace(" *", "*"), [] if params == ["void"] else params)
    return functions


def header_enum(name: str) -> dict:
    """``{enumerator: value}`` of ``typedef enum name {...}``, in order (every enumerator of the
    header has an explicit value)."""
    body = re.search(rf"typedef\s+enum\s+{name}\s*\{{(.*?)\}}", _header_text(), flags=re.S)[1]
    items = [item.split("=") for item in body.split(",") if item.strip()]
    return {key.strip(): int(value) for key, value in items}


def header_defines(prefix: str) -> dict:
    """``{name: int}`` of the header's ``#define <prefix>... <integer>`` lines."""
    return {name: int(value) for name, value in
            re.findall(rf"^#define ({prefix}\w*) (\d+)$", HEADER.read_text(), flags=re.M)}


def declared_functions() -> dict:
    """Every C function lowlevel declares: ``{name: ctypes function}`` (unwrapped)."""
    return {name: getattr(value, "__wrapped__", value) for name, value in vars(ll).items()
            if name.startswith("tp_") and hasattr(getattr(value, "__wrapped__", value),
                                                  "argtypes")}


def handle_parameters(function) -> list:
    """``[(index, handle class), ...]`` of a declared function's handle parameters."""
    return [(i, t) for i, t in enumerate(function.argtypes)
            if isinstance(t, type) and issubclass(t, ll._Handle)]


def test_the_header_parses():
    # at least the structs of 0.1.0; the exact list is test_every_struct_has_a_ctypes_mirror's
    assert len(header_structs()) >= 10 and header_structs()["tp_catenary"][:3] == ["a", "b", "c"]
    assert header_structs()["tp_load_options"][:2] == ["version", "max_file_bytes"]
    assert header_structs()["tp_scene_info"][2:4] == ["bounds_min", "bounds_max"]
    functions = header_functions()
    assert functions["tp_version"] == ("const char*", [])
    assert functions["tp_scene_free"] == ("void", ["tp_scene* scene"])
    assert len(functions["tp_body_mesh"][1]) == 9


# ---- the function table --------------------------------------------------------------------------

C_HANDLE_TYPES = {handle.c_type: handle for handle in HANDLE_TYPES}


def test_every_header_function_is_declared_as_the_header_says():
    header, declared = header_functions(), declared_functions()
    assert sorted(set(header) - set(declared)) == [], "declare these in lowlevel.py"
    assert sorted(set(declared) - set(header)) == []
    for name, (result, params) in header.items():
        function = declared[name]
        assert len(function.argtypes) == len(params), name
        for index, (param, argtype) in enumerate(zip(params, function.argtypes, strict=True)):
            handle = re.fullmatch(r"(?:const )?(tp_\w+)\s*(\*+)\s*\w+", param)
            if handle and handle[1] in C_HANDLE_TYPES:
                want = C_HANDLE_TYPES[handle[1]] if handle[2] == "*" else ll._HANDLE_OUT
                assert argtype is want, (name, index, param, argtype)
            else:
                assert not (isinstance(argtype, type) and issubclass(argtype, ll._Handle)), (
                    name, index, param)
        want_restype = {"void": None, "const char*": ctypes.c_char_p, "int": ctypes.c_int}
        assert function.restype is want_restype[result], name


def test_status_functions_raise_and_others_return():
    assert ll.tp_status_string(-3) == b"taut rope"  # plain c_char_p
    assert ll.tp_version_number() > 0  # an int that is not a status
    size, offset = ctypes.c_size_t(), ctypes.c_size_t()
    assert ll.tp_struct_layout(b"tp_catenary", None, ctypes.byref(size),
                               ctypes.byref(offset)) == ll.Status.TP_OK
    with pytest.raises(ll.NullPointerError, match="out_size is NULL"):
        ll.tp_struct_layout(b"tp_catenary", None, None, ctypes.byref(offset))


# ---- typed handles -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def handles():
    """One open handle of each type but tp_flight (flying takes seconds; a wrong-type test
    needs only the others)."""
    scene = tp.Scene.load(TUNNEL)
    path = tp.Path.from_formation(scene, [scene.start, scene.start])
    first, second = tp.trajectory_pair([[0, 0, 1], [1, 0, 1]], [[0, 1, 1], [1, 1, 1]])
    sync = tp.Sync(first, second)
    mpc = tp.Mpc(horizon_steps=5)
    return {ll.TpScene: scene, ll.TpPath: path, ll.TpTrajectory: first, ll.TpSync: sync,
            ll.TpMpc: mpc, ll.TpCancel: tp.CancelToken()}


def closed_handle(handle_type, handles):
    if handle_type is ll.TpFlight:
        return tp.Flight.__new__(tp.Flight)  # never opened: as closed as a closed one
    if handle_type is ll.TpScene:
        handle = tp.Scene.load(TUNNEL)
    elif handle_type is ll.TpPath:
        handle = tp.Path.from_formation(handles[ll.TpScene], [handles[ll.TpScene].start] * 2)
    elif handle_type is ll.TpTrajectory:
        handle = tp.Trajectory.minimum_snap([[0, 0, 0], [1, 0, 0]], [1.0])
    elif handle_type is ll.TpSync:
        handle = tp.Sync(handles[ll.TpTrajectory], handles[ll.TpTrajectory])
    elif handle_type is ll.TpCancel:
        handle = tp.CancelToken()
    else:
        handle = tp.Mpc(horizon_steps=5)
    handle.close()
    return handle


def arguments(function, handles, index, value) -> list:
    """Arguments that ctypes converts up to ``index`` (where ``value`` goes): real handles,
    0 for numbers, NULL for pointers. Conversion stops at the refused one: C is not called."""
    numbers = (ctypes.c_int, ctypes.c_uint, ctypes.c_uint32, ctypes.c_size_t, ctypes.c_double)
    out = []
    for i, argtype in enumerate(function.argtypes):
        if i == index:
            out.append(value)
        elif isinstance(argtype, type) and issubclass(argtype, ll._Handle):
            out.append(handles[argtype] if argtype in handles else None)
        else:
            out.append(0 if argtype in numbers else None)
    return out


def functions_with_handles():
    return sorted((name, index, handle_type) for name, function in declared_functions().items()
                  for index, handle_type in handle_parameters(function))


def test_every_handle_type_is_a_parameter_somewhere():
    assert {t for _, _, t in functions_with_handles()} == set(HANDLE_TYPES)
    assert len(functions_with_handles()) >= 35


@pytest.mark.parametrize("name, index, expected", functions_with_handles(),
                         ids=lambda v: v if isinstance(v, str) else None)
def test_a_wrong_handle_type_is_refused_before_c(name, index, expected, handles):
    function = getattr(ll, name)
    wrong = [h for t, h in handles.items() if t is not expected]
    wrong += [None, 0x1234, ctypes.c_void_p(0x1234), "scene", np.zeros(6)]
    before = ll.last_error()
    for value in wrong:
        with pytest.raises(TypeError) as info:
            function(*arguments(function.__wrapped__, handles, index, value))
        message = str(info.value)
        assert message.startswith(f"{name} argument {index + 1}: "), message
        assert f"expected {expected.__name__} ({expected.c_type}*)" in message, message
        assert f"got {type(value).__name__}" in message, message
        assert not isinstance(info.value, ctypes.ArgumentError)
    assert ll.last_error() == before  # no call reached the library


@pytest.mark.parametrize("name, index, expected", functions_with_handles(),
                         ids=lambda v: v if isinstance(v, str) else None)
def test_a_closed_handle_is_refused_before_c(name, index, expected, handles):
    function = getattr(ll, name)
    closed = closed_handle(expected, handles)
    assert closed.closed
    with pytest.raises(ValueError, match=rf"^{name} argument {index + 1}: "
                                         rf"{type(closed).__name__} is closed$"):
        function(*arguments(function.__wrapped__, handles, index, closed))


def test_swapped_public_arguments_name_both_types(handles):
    scene, path = handles[ll.TpScene], handles[ll.TpPath]
    with pytest.raises(TypeError, match=r"expected TpScene \(tp_scene\*\), got Path"):
        tp.simulate(path, scene)
    leader = handles[ll.TpTrajectory]
    with pytest.raises(TypeError, match=r"tp_sync_create argument 3: expected TpTrajectory "
                                        r"\(tp_trajectory\*\), got Scene"):
        tp.Sync(leader, scene)
    with pytest.raises(TypeError, match=r"tp_path_from_formation argument 1: .* got Path"):
        tp.Path.from_formation(path, [scene.start] * 2)


def test_other_argument_errors_stay_ctypes_errors(handles):
    scene = handles[ll.TpScene]
    with pytest.raises(ctypes.ArgumentError):
        ll.tp_scene_check_many(scene, np.zeros((2, 6), dtype=np.float32), 2,
                               np.zeros(2, dtype=np.int32))
    with pytest.raises(ctypes.ArgumentError):
        ll.tp_scene_check_many(scene, np.zeros((2, 6)), "two", np.zeros(2, dtype=np.int32))


class FakeHandle(ll._Handle):
    c_type = "tp_fake"

    def __init__(self, pointer, freed):
        self.freed = freed
        super().__init__(pointer)

    def _free(self):
        assert not self.closed  # still open while freed
        self.freed.append(self._pointer.value)


class OtherHandle(FakeHandle):
    c_type = "tp_other"


def test_handle_passes_as_its_pointer_while_open_and_closes_once():
    freed = []
    handle = FakeHandle(ctypes.c_void_p(0x1234), freed)
    assert not handle.closed and "0x1234" in repr(handle)
    assert FakeHandle.from_param(handle).value == 0x1234
    handle.close()
    handle.close()
    assert freed == [0x1234]
    assert handle.closed and "closed" in repr(handle)
    with pytest.raises(ValueError, match="^FakeHandle is closed$"):
        FakeHandle.from_param(handle)
    with pytest.raises(ValueError, match="closed"):
        with handle:
            pass


def test_handle_type_checks_follow_subclasses():
    freed = []
    other = OtherHandle(1, freed)
    assert FakeHandle.from_param(other).value == 1  # an OtherHandle is a FakeHandle
    with pytest.raises(TypeError, match=r"^expected OtherHandle \(tp_other\*\), got FakeHandle$"):
        OtherHandle.from_param(FakeHandle(2, freed))
    with pytest.raises(TypeError, match=r"expected FakeHandle \(tp_fake\*\), got c_void_p"):
        FakeHandle.from_param(ctypes.c_void_p(1))


def test_handle_as_argtype_of_a_raw_ctypes_function():
    freed, seen = [], []
    prototype = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p)
    target = prototype(lambda pointer: seen.append(pointer) or 0)
    callback = prototype(ctypes.cast(target, ctypes.c_void_p).value)  # a C function pointer
    callback.argtypes = [FakeHandle]
    handle = FakeHandle(0x5678, freed)
    assert callback(handle) == 0 and seen == [0x5678]
    with pytest.raises(ctypes.ArgumentError, match="TypeError: expected FakeHandle"):
        callback(ctypes.c_void_p(0x5678))
    handle.close()
    with pytest.raises(ctypes.ArgumentError, match="FakeHandle is closed"):
        callback(handle)
    assert seen == [0x5678] and freed == [0x5678]


def test_handle_context_manager_and_del():
    freed = []
    with FakeHandle(1, freed) as handle:
        assert not handle.closed
    assert handle.closed and freed == [1]
    handle = FakeHandle(2, freed)
    del handle
    gc.collect()
    assert freed == [1, 2]
    with pytest.raises(ValueError, match="NULL"):
        FakeHandle(None, freed)
    assert freed == [1, 2]  # a refused NULL is not freed


# ---- struct layouts ------------------------------------------------------------------------------


def library_layout(struct, field=None) -> tuple:
    size, offset = ctypes.c_size_t(), ctypes.c_size_t()
    ll.tp_struct_layout(struct.encode(), None if field is None else field.encode(),
                        ctypes.byref(size), ctypes.byref(offset))
    return size.value, offset.value


def c_name(structure) -> str:
    """TpFlightSummary -> tp_flight_summary."""
    return re.sub(r"(?<!^)(?=[A-Z])", "_", structure.__name__).lower()


def test_every_struct_has_a_ctypes_mirror_with_the_library_layout():
    mirrors = {c_name(value): value for value in vars(ll).values()
               if isinstance(value, type) and issubclass(value, ctypes.Structure)
               and value.__module__ == ll.__name__}
    structs = header_structs()
    assert sorted(mirrors) == sorted(structs)
    for name, fields in structs.items():
        mirror = mirrors[name]
        assert [field for field, _ in mirror._fields_] == fields, name
        assert ctypes.sizeof(mirror) == library_layout(name)[0], name
        for field in fields:
            descriptor = getattr(mirror, field)
            assert (descriptor.size, descriptor.offset) == library_layout(name, field), \
                f"{name}.{field}"


def test_layouts_are_those_of_the_compiler():
    # LP64 facts, independent of both tables.
    assert library_layout("tp_catenary") == (96, 0)
    assert library_layout("tp_catenary", "direction") == (24, 32)
    assert library_layout("tp_catenary", "vertical") == (4, 88)
    assert library_layout("tp_body_options", "uav_radius") == (8, 8)
    assert library_layout("tp_scene_info", "body") == (48, 8)
    assert library_layout("tp_fly_options", "progress") == (ctypes.sizeof(ctypes.c_void_p),
                                                            ll.TpFlyOptions.progress.offset)


def test_struct_layout_names_unknown_structs_and_fields():
    with pytest.raises(ll.InvalidArgumentError, match="tp_struct_layout: unknown struct 'tp_x'"):
        library_layout("tp_x")
    with pytest.raises(ll.InvalidArgumentError,
                       match="tp_struct_layout: tp_catenary has no field 'd'"):
        library_layout("tp_catenary", "d")
    with pytest.raises(ll.InvalidArgumentError, match="unknown struct 'tp_scene'"):
        library_layout("tp_scene")  # opaque: no layout
    with pytest.raises(ll.NullPointerError, match="struct_name is NULL"):
        ll.tp_struct_layout(None, None, ctypes.byref(ctypes.c_size_t()),
                            ctypes.byref(ctypes.c_size_t()))


# ---- version -------------------------------------------------------------------------------------


def test_the_library_is_the_package_version():
    assert tp.version() == tp.__version__ == ll.__version__
    number = ll.tp_version_number()  # the header's TP_VERSION_NUMBER, compiled in
    assert tp.version() == f"{number // 10000}.{number // 100 % 100}.{number % 100}"


def test_a_version_mismatch_is_an_import_error():
    ll.check_version(tp.__version__)
    with pytest.raises(ImportError, match=rf"is libtetherplan 9\.9\.9, but these bindings are "
                                          rf"{re.escape(tp.__version__)}"):
        ll.check_version("9.9.9")


def test_importing_against_another_version_fails_clearly(tmp_path):
    code = ("import sys, types\n"
            "fake = types.ModuleType('tetherplan._version')\n"
            "fake.__version__ = '0.0.7'\n"
            "sys.modules['tetherplan._version'] = fake\n"
            f"sys.path.insert(0, {str(ROOT / 'python')!r})\n"
            "import tetherplan\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=dict(os.environ),
                            capture_output=True, text=True)
    assert result.returncode != 0
    assert "ImportError" in result.stderr
    assert f"is libtetherplan {tp.__version__}, but these bindings are 0.0.7" in result.stderr


# ---- names from the library ----------------------------------------------------------------------


def test_state_rules_and_plan_statuses_come_from_the_library_in_enum_order():
    for names, enum, prefix in ((STATE_RULES, "tp_state_rule", "TP_RULE_"),
                                (PLAN_STATUSES, "tp_plan_status", "TP_PLAN_")):
        values = header_enum(enum)
        assert list(values.values()) == list(range(len(values))), enum
        assert names == tuple(e[len(prefix):].lower() for e in values), enum
    for value, name in enumerate(STATE_RULES):
        assert ll.tp_state_rule_name(value).decode() == name
    assert ll.tp_state_rule_name(len(STATE_RULES)) == b"unknown"
    assert ll.tp_plan_status_string(len(PLAN_STATUSES)) == b"unknown"


def test_mirrored_enums_and_option_versions_are_the_headers():
    assert {e.name: e.value for e in ll.Status} == header_enum("tp_status")
    assert {e.name: e.value for e in ll.LimitRule} == header_enum("tp_limit_rule")
    assert {e.name: e.value for e in ll.RopeModel} == header_enum("tp_rope_model")
    assert {e.name: e.value for e in ll.PlantModel} == header_enum("tp_plant_model")
    versions = {k: v for k, v in header_defines("TP_").items()
                if k.endswith("_OPTIONS_VERSION")}
    assert versions and versions == {k: getattr(ll, k) for k in versions}
    assert ll.TP_TRAJECTORY_PIECE_COLUMNS == header_defines("TP_")["TP_TRAJECTORY_PIECE_COLUMNS"]
