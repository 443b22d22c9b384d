"""The Cycles lava shader (the seed report's Figure 2 look), driven by temperature alone: emission
coloured by Planck's blackbody at the particle or vertex temperature (`temp_k`, K: the cache's
`temperature`, renamed because Cycles ignores an attribute of that name), its strength rising
linearly from 0 at the crust temperature to max_strength at the vent temperature, and a dark rough
rock that takes over below the crust temperature (the solidus of a thermal preset): a Map Range
from 1 at the solidus to 0 at solidus + band mixes the emission into the rock."""
import bpy

MATERIAL_NAME = "molten_lava"
ROCK_COLOUR = (0.02, 0.018, 0.016, 1.0)
MAX_STRENGTH = 12.0


def _attribute(nodes, name):
    node = nodes.new("ShaderNodeAttribute")
    node.attribute_type = "GEOMETRY"  # mesh vertex and point-cloud attributes
    node.attribute_name = name
    return node


def _map_range(nodes, lo, hi, out_lo, out_hi):
    node = nodes.new("ShaderNodeMapRange")
    node.clamp = True
    for key, value in (("From Min", lo), ("From Max", hi), ("To Min", out_lo), ("To Max", out_hi)):
        node.inputs[key].default_value = value
    return node


def crust_band(crust_k, hot_k):
    """K above the crust temperature over which the glow fades in: a fifth of the cooling range
    (a sharp switch would draw the solidus isotherm as a hard line), at least 10 K."""
    return max(10.0, 0.2 * (hot_k - crust_k))


def lava_material(crust_k=1253.0, hot_k=1400.0, max_strength=MAX_STRENGTH):
    """Creates (or rebuilds) the lava material for a crust (solidus) and a vent temperature, K."""
    mat = bpy.data.materials.get(MATERIAL_NAME) or bpy.data.materials.new(MATERIAL_NAME)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    temp = _attribute(nodes, "temp_k")
    blackbody = nodes.new("ShaderNodeBlackbody")
    strength = _map_range(nodes, crust_k, max(hot_k, crust_k + 1.0), 0.0, max_strength)
    crust = _map_range(nodes, crust_k, crust_k + crust_band(crust_k, hot_k), 1.0, 0.0)
    emission = nodes.new("ShaderNodeEmission")
    rock = nodes.new("ShaderNodeBsdfPrincipled")
    rock.inputs["Base Color"].default_value = ROCK_COLOUR
    rock.inputs["Roughness"].default_value = 0.9
    mix = nodes.new("ShaderNodeMixShader")
    out = nodes.new("ShaderNodeOutputMaterial")
    links.new(temp.outputs["Fac"], blackbody.inputs["Temperature"])
    links.new(temp.outputs["Fac"], strength.inputs["Value"])
    links.new(temp.outputs["Fac"], crust.inputs["Value"])
    links.new(blackbody.outputs["Color"], emission.inputs["Color"])
    links.new(strength.outputs["Result"], emission.inputs["Strength"])
    links.new(crust.outputs["Result"], mix.inputs["Fac"])
    links.new(emission.outputs["Emission"], mix.inputs[1])
    links.new(rock.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], out.inputs["Surface"])
    return mat


def lava_material_for(settings):
    return lava_material(crust_k=settings.crust_temperature, hot_k=settings.vent_temperature)


class MOLTEN_OT_lava_material(bpy.types.Operator):
    bl_idname = "molten.lava_material"
    bl_label = "Lava Shader"
    bl_description = "Rebuild the Cycles lava material from the scene's crust and vent temperatures"

    def execute(self, context):
        lava_material_for(context.scene.molten)
        return {"FINISHED"}


def register():
    bpy.utils.register_class(MOLTEN_OT_lava_material)


def unregister():
    bpy.utils.unregister_class(MOLTEN_OT_lava_material)
