"""Shader node graphs written as expressions: ``g.math("MULTIPLY", a, 2.0)`` links sockets and sets
constants, so a sky or haze formula reads as the formula rather than as node plumbing."""


class Graph:
    def __init__(self, tree):
        self.tree = tree

    def node(self, kind, inputs=None, **settings):
        """A new node of ``kind`` with ``settings`` (node properties) and ``inputs`` {socket: value or socket}."""
        node = self.tree.nodes.new(kind)
        for key, value in settings.items():
            setattr(node, key, value)
        for socket, value in (inputs or {}).items():
            self.set(node.inputs[socket], value)
        return node

    def set(self, socket, value):
        if hasattr(value, "is_linked"):  # a socket: link it
            self.tree.links.new(value, socket)
        elif isinstance(value, (tuple, list)) and len(value) == 3 and socket.type == "RGBA":
            socket.default_value = (*value, 1.0)
        else:
            socket.default_value = value

    def math(self, operation, a, b=0.0, clamp=False):
        node = self.node("ShaderNodeMath", operation=operation, use_clamp=clamp)
        self.set(node.inputs[0], a)
        self.set(node.inputs[1], b)
        return node.outputs[0]

    def vector(self, operation, a, b=(0.0, 0.0, 0.0)):
        node = self.node("ShaderNodeVectorMath", operation=operation)
        self.set(node.inputs[0], a)
        self.set(node.inputs[1], b)
        return node.outputs["Value" if operation in ("DOT_PRODUCT", "LENGTH", "DISTANCE") else "Vector"]

    def smoothstep(self, lo, hi, x):
        return self.node("ShaderNodeMapRange", {"Value": x, "From Min": lo, "From Max": hi},
                         interpolation_type="SMOOTHSTEP").outputs["Result"]

    def mix(self, factor, a, b):
        """Colour ``a`` to ``b`` by ``factor``."""
        node = self.node("ShaderNodeMix", data_type="RGBA")
        self.set(node.inputs["Factor"], factor)
        self.set(node.inputs[6], a)  # A and B of the RGBA variant
        self.set(node.inputs[7], b)
        return node.outputs[2]

    def scale(self, vector, factor):
        node = self.node("ShaderNodeVectorMath", operation="SCALE")
        self.set(node.inputs[0], vector)
        self.set(node.inputs["Scale"], factor)
        return node.outputs["Vector"]

    def xyz(self, vector):
        return self.node("ShaderNodeSeparateXYZ", {"Vector": vector}).outputs
