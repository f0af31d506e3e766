#!/usr/bin/python3
"""docs/ros_api.md cannot drift from the code (run by test/docs/ros_api.test, so its result reaches
the JUnit summary of scripts/test; it needs no ROS graph: `--no-ros` runs it as a plain unittest).

From the sources it extracts, per nodelet of nodelets.xml (the files src/nodelets/<stem>*.cpp/.h of
its class, e.g. SlamNodelet -> slam_nodelet*.cpp, plus every src/bridge function they call,
transitively): the parameters read (`x.param("name"`, `x.param<T>("name"`, `readParam(nh, "name"`,
`getParam("name"`, `ros::param::param("/name"`, and a literal name passed to a bridge helper that
reads a parameter by a variable name), the topics advertised and subscribed (`advertise<T>("name"`,
`subscribe<T>("name"` or `subscribe("name"`, message_filters' `x.subscribe(nh, "name"`,
`SubscribeOptions::create<T>("name"`), the services
served (`advertiseService("name"`) and called (`serviceClient<T>("name"`), the actions served and
used (`new XServer(nh, "name"` / `new XClient(nh, "name"`); from launch/ every `<arg name=...>` of
each launch file; from src/nodes every executable. Then checks that each appears in docs/ros_api.md
under the right nodelet and list, with the type the code names, that every name the doc lists is
in the code, and that the literal defaults of the nodelets' own `param` calls (a literal, a member
initialized in the class, or a field of a core Config struct the nodelet declares) are the doc's. The defaults of the Config struct parameters are checked
by test/docs/test_ros_api_defaults.cpp, from the structs themselves."""
import os
import re
import sys
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", ".."))
DOC = os.path.join(ROOT, "docs", "ros_api.md")
KINDS = ("Subscribed topics", "Published topics", "Services", "Services called", "Action servers",
         "Action clients", "Parameters")
PROJECT_TYPES = ("MapGraph", "Info", "PlannedPath", "PatrolStatus", "PlannerStatus", "GetMap", "LabelNode",
                 "NewSession", "SaveDatabase", "SetPaused", "TemporaryLink", "SetGoal", "CancelGoal",
                 "SetWaypoints", "GetWaypoints", "LabelWaypoint", "SaveOctoMap", "SimTeleport",
                 "SimResetOdometry", "SimSetDoor", "GraphNode", "GraphLink", "Waypoint")


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def ros_type(cpp):
    """C++ message type -> ROS name: nav_msgs::OccupancyGrid -> nav_msgs/OccupancyGrid, MapGraph -> splam_mm/MapGraph."""
    cpp = cpp.strip()
    for suffix in ("::ConstPtr", "::Ptr"):
        if cpp.endswith(suffix):
            cpp = cpp[:-len(suffix)]
    parts = cpp.split("::")
    if parts[0] == "splam_mm":
        parts = parts[1:]
    if len(parts) == 1 and parts[0] in PROJECT_TYPES:
        return "splam_mm/" + parts[0]
    return "/".join(parts) if len(parts) == 2 else None


def functions(text):
    """Top-level function definitions of a clang-formatted file: {name: [bodies]} (overloads merged)."""
    out = {}
    for m in re.finditer(r"^[A-Za-z][^\n;{}]*?\b(\w+)\s*\(([^;{}]*?)\)\s*(?:const\s*)?\{\s*$(.*?)^\}", text, re.M | re.S):
        out.setdefault(m.group(1), []).append((m.group(2), m.group(3)))
    return out


PARAM_PATTERNS = [
    r"\b(\w+)\.param\s*(?:<[^>]*>)?\s*\(\s*\"([^\"]+)\"",
    r"\breadParam\s*\(\s*(\w+)\s*,\s*\"([^\"]+)\"",
    r"\b(\w+)\.getParam\s*\(\s*\"([^\"]+)\"",
    r"\b(ros::param)::param\s*(?:<[^>]*>)?\s*\(\s*\"([^\"]+)\"",
]


def doc_name(receiver, name):
    """A parameter as the doc writes it: ~name for the private node handle, /name when absolute."""
    if name.startswith("/"):
        return name
    return name if receiver == "nh" else "~" + name


class CodeApi:
    """What the code reads, advertises and calls, per nodelet."""

    def __init__(self, root):
        self.root = root
        self.bridge = {}
        for name in sorted(os.listdir(os.path.join(root, "src", "bridge"))):
            if name.endswith(".cpp"):
                for fn, defs in functions(strip_comments(read(os.path.join(root, "src", "bridge", name)))).items():
                    self.bridge.setdefault(fn, []).extend(defs)
        # Helpers that read a parameter whose name is their argument (readBackend(nh, "optimizer/backend", ...)).
        self.forwarding = {fn for fn, defs in self.bridge.items()
                           if any(re.search(r"\breadParam\s*\(\s*\w+\s*,\s*[a-z_]\w*\s*,", body) for _, body in defs)}
        xml = read(os.path.join(root, "nodelets.xml"))
        self.nodelets = dict(re.findall(r'name="splam_mm/(\w+)"\s+type="splam_mm::nodelets::(\w+)"', xml))
        self.files = {}
        sources = sorted(f for f in os.listdir(os.path.join(root, "src", "nodelets")) if f.endswith((".cpp", ".h")))
        self.unattributed = []
        for f in sources:
            owner = [n for n, cls in self.nodelets.items() if f.startswith(self.stem(cls))]
            if owner:
                self.files.setdefault(owner[0], []).append(f)
            elif f.endswith(".cpp"):
                self.unattributed.append(f)

    @staticmethod
    def stem(cls):
        return re.sub(r"(?<!^)(?=[A-Z])", "_", cls).lower()  # SlamNodelet -> slam_nodelet

    def text(self, nodelet):
        return "\n".join(strip_comments(read(os.path.join(self.root, "src", "nodelets", f)))
                         for f in self.files.get(nodelet, []))

    def bridge_bodies(self, text):
        """Bodies of the bridge functions `text` calls, transitively."""
        seen, todo, bodies = set(), [text], []
        while todo:
            for fn in re.findall(r"\b(\w+)\s*\(", todo.pop()):
                if fn in self.bridge and fn not in seen and fn != "readParam":
                    seen.add(fn)
                    for _, body in self.bridge[fn]:
                        bodies.append(body)
                        todo.append(body)
        return bodies

    def params(self, nodelet):
        """{doc name: default expression of a direct nodelet read, or None}"""
        text = self.text(nodelet)
        out = {}
        for part, direct in [(text, True)] + [(b, False) for b in self.bridge_bodies(text)]:
            for pattern in PARAM_PATTERNS:
                for m in re.finditer(pattern, part):
                    receiver = "pnh" if m.group(1) in ("pnh", "pnh_", "nh_private") or not direct else m.group(1)
                    if m.group(1) == "ros::param":
                        receiver = "nh"
                    name = doc_name(receiver, m.group(2))
                    out.setdefault(name, self.default_of(part, m.end()) if direct else None)
            for fn in self.forwarding:
                for m in re.finditer(r"\b%s\s*\(\s*\w+\s*,\s*\"([^\"]+)\"" % fn, part):
                    out.setdefault("~" + m.group(1), None)
        return out

    def default_of(self, text, end):
        """The last argument of a param call whose name ends at `end`: param("n", var, DEFAULT) or param("n", DEFAULT)."""
        depth, i, args, start = 1, end, [], end
        while i < len(text) and depth:
            c = text[i]
            if c in "([{":
                depth += 1
            elif c in ")]}":
                depth -= 1
            elif c == "," and depth == 1:
                args.append(text[start:i])
                start = i + 1
            i += 1
        args.append(text[start:i - 1])
        args = [a.strip() for a in args if a.strip()]
        return args[-1] if args else None

    def topics(self, nodelet):
        text = self.text(nodelet)
        pub, sub, srv, cli, aserv, acli = {}, {}, {}, {}, {}, {}
        for m in re.finditer(r"\badvertise\s*<\s*([\w:]+)\s*>\s*\(\s*\"([^\"]+)\"", text):
            pub[m.group(2)] = ros_type(m.group(1))
        for m in re.finditer(r"\bsubscribe\s*(?:<\s*([\w:]+)\s*>)?\s*\(\s*\"([^\"]+)\"", text):
            sub[m.group(2)] = ros_type(m.group(1)) if m.group(1) else None
        for m in re.finditer(r"\b(\w+)\.subscribe\s*\(\s*\w+\s*,\s*\"([^\"]+)\"", text):  # message_filters
            sub[m.group(2)] = None
        for m in re.finditer(r"\bSubscribeOptions::create\s*<\s*([\w:]+)\s*>\s*\(\s*\"([^\"]+)\"", text):
            sub[m.group(2)] = ros_type(m.group(1))  # a subscription on a callback queue of its own
        for m in re.finditer(r"\badvertiseService\s*\(\s*\"([^\"]+)\"", text):
            srv[m.group(1)] = None
        for m in re.finditer(r"\bserviceClient\s*<\s*([\w:]+)\s*>\s*\(\s*\"([^\"]+)\"", text):
            cli[m.group(2)] = ros_type(m.group(1))
        for m in re.finditer(r"\bnew\s+(\w+)\s*\(\s*[\w().]+\s*,\s*\"([^\"]+)\"", text):
            (aserv if m.group(1).endswith("Server") else acli)[m.group(2)] = None
        return {"Published topics": pub, "Subscribed topics": sub, "Services": srv, "Services called": cli,
                "Action servers": aserv, "Action clients": acli}

    def struct_default(self, nodelet, expr):
        """`var.field` where the nodelet declares `core::XConfig var;`: the field's in-class initializer
        in include/splam_mm/core (e.g. IcpOdometry's icp.correspondence_ratio -> IcpConfig's 0.3)."""
        m = re.fullmatch(r"(\w+)\.(\w+)", expr or "")
        if not m:
            return None
        decl = re.search(r"\bcore::(\w+)\s+%s\s*;" % m.group(1), self.text(nodelet))
        if not decl:
            return None
        for base, _, names in os.walk(os.path.join(self.root, "include", "splam_mm", "core")):
            for n in names:
                body = re.search(r"\bstruct %s\s*\{(.*?)^\};" % decl.group(1),
                                 strip_comments(read(os.path.join(base, n))), re.S | re.M)
                if body:
                    init = re.search(r"\b%s\s*=\s*([-+\w.]+)\s*[,;]" % m.group(2), body.group(1))
                    return init.group(1) if init else None
        return None

    def member_default(self, nodelet, member):
        """The in-class initializer of `member` in the nodelet's files: `member = literal` or `member{literal}`."""
        text = self.text(nodelet)
        m = re.search(r"\b%s\s*(?:=\s*|\{)(\"[^\"]*\"|[-+\w.]+)" % re.escape(member), text)
        return m.group(1) if m else None


def parse_doc(path):
    """{nodelet: {kind: {name: (type or None, default cell or None)}}} plus launch and node sections."""
    doc, launch, nodes = {}, {}, set()
    nodelet = kind = launch_file = None
    section = None
    for line in read(path).splitlines():
        m = re.match(r"^## (.*)", line)
        if m:
            title = m.group(1).strip()
            section = title
            n = re.match(r"splam_mm/(\w+)", title)
            nodelet = n.group(1) if n else None
            if nodelet:
                doc.setdefault(nodelet, {k: {} for k in KINDS})
            kind = launch_file = None
            continue
        m = re.match(r"^### (.*)", line)
        if m:
            title = m.group(1).strip()
            kind = title if title in KINDS else None
            f = re.match(r"`?([\w/]+\.launch)`?", title)
            launch_file = f.group(1) if section == "Launch files" and f else None
            if launch_file:
                launch.setdefault(launch_file, set())
            if section == "Nodes" and re.match(r"`?(\w+)`?", title):
                nodes.add(re.match(r"`?(\w+)`?", title).group(1))
            continue
        if nodelet and kind == "Parameters":
            m = re.match(r"^\|\s*`([^`]+)`\s*\|\s*([^|]*)\|([^|]*)\|", line)
            if m:
                default = m.group(3).strip().strip("`")
                doc[nodelet][kind][m.group(1)] = (m.group(2).strip(), default)
        elif nodelet and kind:
            m = re.match(r"^- `([^`]+)` \(`?([\w/]+)`?", line)
            if m:
                doc[nodelet][kind][m.group(1)] = (m.group(2), None)
        elif launch_file:
            m = re.match(r"^\|\s*`([^`]+)`\s*\|", line)
            if m:
                launch[launch_file].add(m.group(1))
    return doc, launch, nodes


def literal(expr):
    """A C++ default expression -> its text when it is a literal, else None."""
    if expr is None:
        return None
    m = re.fullmatch(r'(?:std::string\s*\(\s*)?"([^"]*)"\s*\)?', expr)
    if m:
        return m.group(1)
    if re.fullmatch(r"true|false|[-+]?\d+(\.\d*)?([eE][-+]?\d+)?", expr):
        return expr
    return None


def same(doc, code):
    if doc == code or (doc == '""' and code == ""):
        return True
    try:
        return abs(float(doc) - float(code)) <= 1e-9 * max(1.0, abs(float(code)))
    except ValueError:
        return False


class RosApiDoc(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.code = CodeApi(ROOT)
        cls.doc, cls.launch, cls.nodes = parse_doc(DOC)

    def test_every_nodelet_has_a_section_and_every_source_file_an_owner(self):
        self.assertEqual(len(self.code.nodelets), 7, "nodelets.xml: %s" % sorted(self.code.nodelets))
        self.assertEqual(sorted(self.doc), sorted(self.code.nodelets), "## splam_mm/<Nodelet> sections of the doc")
        self.assertEqual(self.code.unattributed, [], "src/nodelets files that belong to no nodelet of nodelets.xml")

    def test_parameters_are_documented_both_ways(self):
        problems = []
        for nodelet in sorted(self.code.nodelets):
            code = self.code.params(nodelet)
            doc = self.doc.get(nodelet, {}).get("Parameters", {})
            problems += ["splam_mm/%s reads %s: not documented" % (nodelet, n) for n in sorted(set(code) - set(doc))]
            problems += ["splam_mm/%s documents %s: not read by the code" % (nodelet, n) for n in sorted(set(doc) - set(code))]
        self.assertEqual(problems, [], "\n" + "\n".join(problems))

    def test_direct_parameter_defaults(self):
        problems, checked = [], 0
        for nodelet in sorted(self.code.nodelets):
            doc = self.doc.get(nodelet, {}).get("Parameters", {})
            for name, expr in sorted(self.code.params(nodelet).items()):
                value = literal(expr)
                if value is None and expr and re.fullmatch(r"\w+_", expr):
                    value = literal(self.code.member_default(nodelet, expr))
                if value is None:
                    value = literal(self.code.struct_default(nodelet, expr))
                if value is None or name not in doc:
                    continue
                checked += 1
                if not same(doc[name][1], value):
                    problems.append("splam_mm/%s %s: the doc's default is %r, the code's %r" % (nodelet, name, doc[name][1], value))
        self.assertEqual(problems, [], "\n" + "\n".join(problems))
        self.assertGreater(checked, 15, "too few literal defaults found: the extraction is broken (the nodelets' own parameters read in bridge *NodeletParams have their defaults checked by test_ros_api_defaults)")

    def test_topics_services_and_actions_are_documented_both_ways(self):
        problems = []
        for nodelet in sorted(self.code.nodelets):
            for kind, code in self.code.topics(nodelet).items():
                doc = self.doc.get(nodelet, {}).get(kind, {})
                problems += ["splam_mm/%s %s: %s not documented" % (nodelet, kind, n) for n in sorted(set(code) - set(doc))]
                problems += ["splam_mm/%s %s: %s documented, not in the code" % (nodelet, kind, n) for n in sorted(set(doc) - set(code))]
                for n, t in sorted(code.items()):
                    if t and n in doc and doc[n][0] != t:
                        problems.append("splam_mm/%s %s: %s is %s in the code, %s in the doc" % (nodelet, kind, n, t, doc[n][0]))
        self.assertEqual(problems, [], "\n" + "\n".join(problems))

    def test_launch_arguments_and_nodes(self):
        problems = []
        launch_dir = os.path.join(ROOT, "launch")
        files = []
        for base, _, names in os.walk(launch_dir):
            files += [os.path.relpath(os.path.join(base, n), launch_dir) for n in names if n.endswith(".launch")]
        for f in sorted(files):
            text = strip_xml_includes(read(os.path.join(launch_dir, f)))
            # An arg a user can set: one without value= (value= makes a fixed local constant).
            args = {m.group(1) for m in re.finditer(r"<arg\s+name=\"([^\"]+)\"([^>]*)>", text) if "value=" not in m.group(2)}
            documented = self.launch.get(f)
            if documented is None:
                problems.append("launch/%s: no ### section under ## Launch files" % f)
                continue
            problems += ["launch/%s: arg %s not documented" % (f, a) for a in sorted(args - documented)]
            problems += ["launch/%s: arg %s documented, not in the file" % (f, a) for a in sorted(documented - args)]
        problems += ["launch/%s documented, no such file" % f for f in sorted(set(self.launch) - set(files))]
        nodes = {n[:-4] for n in os.listdir(os.path.join(ROOT, "src", "nodes")) if n.endswith(".cpp")}
        problems += ["src/nodes/%s.cpp: not under ## Nodes" % n for n in sorted(nodes - self.nodes)]
        problems += ["## Nodes: %s is not in src/nodes" % n for n in sorted(self.nodes - nodes)]
        self.assertEqual(problems, [], "\n" + "\n".join(problems))

    def test_the_extraction_finds_what_it_must(self):
        """Guards against a pattern that silently matches nothing (the test would then pass on any doc)."""
        slam = self.code.params("Slam")
        for name in ("~map_frame", "~memory/stm_size", "~optimizer/backend", "~map_3d_period", "~cloud/voxel_size"):
            self.assertIn(name, slam)
        self.assertIn("~database_path", slam)  # read in bridge (readSlamNodeletParams): its default is test_ros_api_defaults'
        icp = self.code.params("IcpOdometry")["~icp/correspondence_ratio"]
        self.assertEqual(self.code.struct_default("IcpOdometry", icp), "0.3")  # IcpConfig's
        topics = self.code.topics("Slam")
        self.assertEqual(topics["Published topics"].get("map"), "nav_msgs/OccupancyGrid")
        self.assertIn("rgb/image", topics["Subscribed topics"])  # message_filters
        self.assertIn("static_map", topics["Services"])
        self.assertIn("move_base", self.code.topics("MetricPlanner")["Action servers"])
        self.assertIn("move_base", self.code.topics("TopologicalPlanner")["Action clients"])
        self.assertEqual(self.code.topics("Patrol")["Services called"].get("set_goal"), "splam_mm/SetGoal")
        self.assertIn("/use_sim_time", self.code.params("Simulator"))
        self.assertIn("~seed", self.code.params("Simulator"))  # through bridge::readSimulatorConfig


def strip_xml_includes(text):
    """A launch file without its comments and the <arg> lines passed to an <include> (value=, not declared)."""
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    return re.sub(r"<include\b.*?</include>", "", text, flags=re.S)


if __name__ == "__main__":
    if "--no-ros" in sys.argv:  # plain unittest, e.g. while editing the doc
        sys.argv.remove("--no-ros")
        unittest.main()
    else:
        import rostest
        rostest.rosrun("splam_mm", "ros_api_doc", RosApiDoc)
