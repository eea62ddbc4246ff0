<?xml version="1.0"?>
<!-- A backhoe excavator for exmo's URDF import (docs/urdf.md). Its fixture has the eXact arm's
     link lengths; the link frames are turned against the links (non-zero rpy at every joint)
     and the joint axes are +y and -y, as real URDFs have them. Inertias and meshes are left out:
     the import reads only the kinematic chain and the limits. -->
<robot name="exmo_excavator">
  <link name="boð