<!-- Nodelet plugins of splam_mm (DESIGN.md §4). The plugin library splam_mm_ros is built from
     src/nodelets and src/bridge; classes are declared here as they are added. -->
<library path="lib/libsplam_mm_ros">
</library>
