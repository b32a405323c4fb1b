<?xml version='1.0' encoding='UTF-8'?>
<!-- tcs_identifier outputs for PlotJuggler (docs/nodes.md, "PlotJuggler"): model tracking,
     root namespace. Per value: position = the value, velocity = its standard deviation
     (NaN where the law keeps none), effort = 1 trusted / 0 not trusted. -->
<root>
 <tabbed_widget name="Main Window" parent="main_window">
  <Tab containers="1" tab_name="parameters">
   <Container>
    <DockSplitter orientation="-" count="3" sizes="0.333333;0.333333;0.333333">
     <DockArea name="physical parameters">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/parameters/a_x/position" color="#1f77b4"/>
       <curve name="/parameters/b_x/position" color="#d62728"/>
       <curve name="/parameters/a_y/position" color="#1ac938"/>
       <curve name="/parameters/b_y/position" color="#ff7f0e"/>
       <curve name="/parameters/k/position" color="#f14cc1"/>
      </plot>
     </DockArea>
     <DockArea name="trusted (1) / not (0)">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/parameters/a_x/effort" color="#1f77b4"/>
       <curve name="/parameters/b_x/effort" color="#d62728"/>
       <curve name="/parameters/a_y/effort" color="#1ac938"/>
       <curve name="/parameters/b_y/effort" color="#ff7f0e"/>
       <curve name="/parameters/k/effort" color="#f14cc1"/>
      </plot>
     </DockArea>
     <DockArea name="standard deviation">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/parameters/a_x/velocity" color="#1f77b4"/>
       <curve name="/parameters/b_x/velocity" color="#d62728"/>
       <curve name="/parameters/a_y/velocity" color="#1ac938"/>
       <curve name="/parameters/b_y/velocity" color="#ff7f0e"/>
       <curve name="/parameters/k/velocity" color="#f14cc1"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <Tab containers="1" tab_name="estimates">
   <Container>
    <DockSplitter orientation="-" count="3" sizes="0.333333;0.333333;0.333333">
     <DockArea name="model parameter estimates">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/estimates/ahat_x/position" color="#1f77b4"/>
       <curve name="/estimates/bhat_x/position" color="#d62728"/>
       <curve name="/estimates/ahat_y/position" color="#1ac938"/>
       <curve name="/estimates/ahat_py/position" color="#ff7f0e"/>
       <curve name="/estimates/ahat_theta/position" color="#f14cc1"/>
       <curve name="/estimates/ahat_upsilon/position" color="#9467bd"/>
      </plot>
     </DockArea>
     <DockArea name="trusted (1) / not (0)">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/estimates/ahat_x/effort" color="#1f77b4"/>
       <curve name="/estimates/bhat_x/effort" color="#d62728"/>
       <curve name="/estimates/ahat_y/effort" color="#1ac938"/>
       <curve name="/estimates/ahat_py/effort" color="#ff7f0e"/>
       <curve name="/estimates/ahat_theta/effort" color="#f14cc1"/>
       <curve name="/estimates/ahat_upsilon/effort" color="#9467bd"/>
      </plot>
     </DockArea>
     <DockArea name="standard deviation">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/estimates/ahat_x/velocity" color="#1f77b4"/>
       <curve name="/estimates/bhat_x/velocity" color="#d62728"/>
       <curve name="/estimates/ahat_y/velocity" color="#1ac938"/>
       <curve name="/estimates/ahat_py/velocity" color="#ff7f0e"/>
       <curve name="/estimates/ahat_theta/velocity" color="#f14cc1"/>
       <curve name="/estimates/ahat_upsilon/velocity" color="#9467bd"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <Tab containers="1" tab_name="prediction errors">
   <Container>
    <DockSplitter orientation="-" count="2" sizes="0.500000;0.500000">
     <DockArea name="prediction errors e = zhat - z">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/prediction_errors/36.1/position" color="#1f77b4"/>
       <curve name="/prediction_errors/36.2/position" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="equation trusted (1) / not (0)">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="1.000000" top="1.000000" bottom="0.000000"/>
       <limitY/>
       <curve name="/prediction_errors/36.1/effort" color="#1f77b4"/>
       <curve name="/prediction_errors/36.2/effort" color="#d62728"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
 <!-- - - - - - - - - - - - - - - -->
 <Plugins>
  <plugin ID="ROS2 Topic Subscriber">
   <selected_topics>
    <topic name="/estimates"/>
    <topic name="/parameters"/>
    <topic name="/prediction_errors"/>
   </selected_topics>
  </plugin>
 </Plugins>
 <previouslyLoaded_Datafiles/>
 <customMathEquations/>
 <snippets/>
</root>
