"""The Cycles lava shader (the seed report's Figure 2 look): blackbody emission from the particle
temperature (`temp_k`, K), fading into a dark rough crust with age (`age`, s)."""
import bpy

MATERIAL_NAME = "molten_lava"


def _attribute(nodes, name):
    node = nodes.new("ShaderNodeAttribute")
    node.attribute_type = "GEOMETRY"  # point-cloud attributes (Mesh to Points keeps them on the points)
    node.attribute_name = name
    return node


def _map_range(nodes, lo, hi, out_lo, out_hi):
    node = nodes.new("ShaderNodeMapRange")
    node.clamp = True
    for key, value in (("From Min", lo), ("From Max", hi), ("To Min", out_lo), ("To Max", out_hi)):
        node.inputs[key].default_value = value
    return node


def lava_material(crust_age=3.0, glow_min_k=700.0, glow_max_k=1400.0, max_strength=12.0):
    """Creates (or rebuilds) the lava material. Emission colour: Planck blackbody at temp_k; strength:
    0 at glow_min_k rising to max_strength at glow_max_k; crust mix: age / crust_age (clamped)."""
    mat = bpy.data.materials.get(MATERIAL_NAME) or bpy.data.materials.new(MATERIAL_NAME)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    temp, age = _attribute(nodes, "temp_k"), _attribute(nodes, "age")
    blackbody = nodes.new("ShaderNodeBlackbody")
    strength = _map_range(nodes, glow_min_k, glow_max_k, 0.0, max_strength)
    crust = _map_range(nodes, 0.0, crust_age, 0.0, 1.0)
    emission = nodes.new("ShaderNodeEmission")
    rock = nodes.new("ShaderNodeBsdfPrincipled")
    rock.inputs["Base Color"].default_value = (0.02, 0.018, 0.016, 1.0)
    rock.inputs["Roughness"].default_value = 0.9
    mix = nodes.new("ShaderNodeMixShader")
    out = nodes.new("ShaderNodeOutputMaterial")
    links.new(temp.outputs["Fac"], blackbody.inputs["Temperature"])
    links.new(temp.outputs["Fac"], strength.inputs["Value"])
    links.new(blackbody.outputs["Color"], emission.inputs["Color"])
    links.new(strength.outputs["Result"], emission.inputs["Strength"])
    links.new(age.outputs["Fac"], crust.inputs["Value"])
    links.new(crust.outputs["Result"], mix.inputs["Fac"])
    links.new(emission.outputs["Emission"], mix.inputs[1])
    links.new(rock.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], out.inputs["Surface"])
    return mat


class MOLTEN_OT_lava_material(bpy.types.Operator):
    bl_idname = "molten.lava_material"
    bl_label = "Lava Shader"
    bl_description = "Rebuild the Cycles lava material from the scene's crust age"

    def execute(self, context):
        lava_material(crust_age=context.scene.molten.crust_age)
        return {"FINISHED"}


def register():
    bpy.utils.register_class(MOLTEN_OT_lava_material)


def unregister():
    bpy.utils.unregister_class(MOLTEN_OT_lava_material)
