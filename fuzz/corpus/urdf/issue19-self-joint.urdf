<robot name="r"><link name="base"/><link name="arm"/>
<joint name="knot" type="revolute"><parent link="arm"/><child link="arm"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>